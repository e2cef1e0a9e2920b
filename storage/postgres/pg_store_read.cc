// PgStore: listing case bases, behaviors and configurations, Read (everything, sorted),
// ListEvaluations and Count. Each call reads one snapshot.
#include <algorithm>
#include <map>
#include <tuple>
#include <utility>

#include "storage/postgres/pg_casebase.h"
#include "storage/postgres/pg_content.h"
#include "storage/postgres/pg_evaluations.h"
#include "storage/postgres/pg_store.h"

namespace bblib {

Result<std::vector<Schema>> PgStore::ListCaseBases() {
  std::vector<Schema> out;
  Status done = Transact(Mode::kRead, [&](pg::Tx& tx) -> Status {
    out.clear();
    for (const auto& name : pg::ListCaseBaseNames(tx)) {
      BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, name));
      out.push_back(info->schema);
    }
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return out;
}

Result<Schema> PgStore::GetCaseBase(const std::string& casebase) {
  Schema schema;
  Status done = Transact(Mode::kRead, [&](pg::Tx& tx) -> Status {
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, casebase));
    schema = info->schema;
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return schema;
}

Result<Behavior> PgStore::GetBehavior(const std::string& casebase, const std::string& name) {
  Behavior behavior;
  Status done = Transact(Mode::kRead, [&](pg::Tx& tx) -> Status {
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, casebase));
    auto id = pg::FindBehaviorId(tx, info->id, name);
    if (!id) {
      return NotFound("behavior '" + name + "' does not exist in case base '" + casebase + "'");
    }
    BBLIB_ASSIGN_OR_RETURN(behavior, pg::ReadBehaviorRow(tx, *id));
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return behavior;
}

Result<std::vector<Behavior>> PgStore::ListBehaviors(const std::string& casebase) {
  std::vector<Behavior> out;
  Status done = Transact(Mode::kRead, [&](pg::Tx& tx) -> Status {
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, casebase));
    BBLIB_ASSIGN_OR_RETURN(out, pg::ReadBehaviors(tx, info->id));
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return out;
}

Result<ConfigurationSpec> PgStore::GetConfiguration(const std::string& casebase,
                                                    const std::string& name) {
  ConfigurationSpec spec;
  Status done = Transact(Mode::kRead, [&](pg::Tx& tx) -> Status {
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, casebase));
    auto ref = Configuration(tx, *info, name);
    if (!ref) {
      return NotFound("configuration '" + name + "' does not exist in case base '" + casebase +
                      "'");
    }
    BBLIB_ASSIGN_OR_RETURN(spec, pg::ReadConfigurationRow(tx, ref->id));
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return spec;
}

Result<std::vector<ConfigurationSpec>> PgStore::ListConfigurations(const std::string& casebase) {
  std::vector<ConfigurationSpec> out;
  Status done = Transact(Mode::kRead, [&](pg::Tx& tx) -> Status {
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, casebase));
    BBLIB_ASSIGN_OR_RETURN(out, pg::ReadConfigurations(tx, info->id));
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return out;
}

Result<CaseBaseContent> PgStore::ReadCaseBase(pg::Tx& tx, const CaseBaseInfo& info) {
  CaseBaseContent content;
  content.schema = info.schema;
  BBLIB_ASSIGN_OR_RETURN(content.behaviors, pg::ReadBehaviors(tx, info.id));
  BBLIB_ASSIGN_OR_RETURN(content.configurations, pg::ReadConfigurations(tx, info.id));
  std::size_t state_width = info.schema.state.size();
  std::size_t performance_width = info.schema.performance.size();

  // Experiences by (origin, experience_id) in byte order, then their values by row id.
  std::map<std::int64_t, std::size_t> rows;
  for (const auto& s : tx.exec_params(
           "SELECT e.id, e.origin, e.experience_id, n.name, e.setup, e.source, e.outcome, "
           "e.committed_at_ms FROM experiences e JOIN configuration_names n ON "
           "n.configuration_id = e.configuration_id AND n.position = 0 WHERE e.casebase_id = $1 "
           "ORDER BY e.origin COLLATE \"C\", e.experience_id COLLATE \"C\"",
           info.id)) {
    Experience e;
    e.origin = pg::Text(s[1]);
    e.experience_id = pg::Text(s[2]);
    e.configuration = pg::Text(s[3]);
    e.setup = pg::Text(s[4]);
    e.source = pg::Text(s[5]);
    e.outcome = pg::Text(s[6]) == "failure" ? Outcome::kFailure : Outcome::kOk;
    e.committed_at_ms = pg::Int(s[7]);
    e.state.assign(state_width, kAbsent);
    e.performance.assign(performance_width, PerformanceValue{});
    rows[pg::Int(s[0])] = content.experiences.size();
    content.experiences.push_back(std::move(e));
  }
  for (const auto& s : tx.exec_params(
           "SELECT s.experience_id, s.feature_id, s.value FROM experience_state s JOIN "
           "experiences e ON e.id = s.experience_id WHERE e.casebase_id = $1",
           info.id)) {
    int index = info.StateIndex(pg::Int(s[1]));
    auto row = rows.find(pg::Int(s[0]));
    if (index < 0 || row == rows.end()) continue;
    content.experiences[row->second].state[static_cast<std::size_t>(index)] = pg::Double(s[2]);
  }
  for (const auto& s : tx.exec_params(
           "SELECT p.experience_id, p.feature_id, p.mean, p.std FROM experience_performance p "
           "JOIN experiences e ON e.id = p.experience_id WHERE e.casebase_id = $1",
           info.id)) {
    int index = info.PerformanceIndex(pg::Int(s[1]));
    auto row = rows.find(pg::Int(s[0]));
    if (index < 0 || row == rows.end()) continue;
    content.experiences[row->second].performance[static_cast<std::size_t>(index)] = {
        pg::Double(s[2]), s[3].is_null() ? kAbsent : pg::Double(s[3])};
  }

  // Aggregates by digest.
  for (const auto& s : tx.exec_params(
           "SELECT a.id, a.digest, n.name, a.setup, a.source, a.context_id, a.n, a.failures, "
           "a.committed_at_ms FROM aggregates a JOIN configuration_names n ON "
           "n.configuration_id = a.configuration_id AND n.position = 0 WHERE a.casebase_id = $1 "
           "ORDER BY a.digest COLLATE \"C\"",
           info.id)) {
    Aggregate a;
    a.digest = pg::Text(s[1]);
    a.configuration = pg::Text(s[2]);
    a.setup = pg::Text(s[3]);
    a.source = pg::Text(s[4]);
    a.stats.n = pg::Int(s[6]);
    a.stats.failures = pg::Int(s[7]);
    a.committed_at_ms = pg::Int(s[8]);
    a.context = pg::LoadContext(tx, info, pg::Int(s[5]));
    a.stats.features = pg::LoadAggregateFeatures(tx, info, pg::Int(s[0]));
    content.aggregates.push_back(std::move(a));
  }
  return content;
}

Result<LibraryContent> PgStore::Read(const std::string& casebase) {
  LibraryContent content;
  Status done = Transact(Mode::kRead, [&](pg::Tx& tx) -> Status {
    content = LibraryContent{};
    std::vector<std::string> names = {casebase};
    if (casebase.empty()) names = pg::ListCaseBaseNames(tx);
    for (const auto& name : names) {
      BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, name));
      BBLIB_ASSIGN_OR_RETURN(CaseBaseContent one, ReadCaseBase(tx, *info));
      content.casebases.push_back(std::move(one));
    }
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return content;
}

std::vector<EvaluationRecord> PgStore::ReadEvaluations(pg::Tx& tx, const CaseBaseInfo& info) {
  struct Row {
    std::int64_t configuration_id, context_id;
    EvaluationRecord record;
  };
  std::vector<Row> evaluations;
  std::map<std::int64_t, std::size_t> by_id;
  for (const auto& s : tx.exec_params(
           "SELECT v.id, v.configuration_id, v.context_id, v.setup, v.n, v.failures FROM "
           "evaluations v JOIN contexts x ON x.id = v.context_id WHERE x.casebase_id = $1",
           info.id)) {
    Row row{pg::Int(s[1]), pg::Int(s[2]), {}};
    row.record.setup = pg::Text(s[3]);
    row.record.stats.n = pg::Int(s[4]);
    row.record.stats.failures = pg::Int(s[5]);
    row.record.stats.features.resize(info.schema.performance.size());
    by_id[pg::Int(s[0])] = evaluations.size();
    evaluations.push_back(std::move(row));
  }
  std::map<std::int64_t, Context> contexts;
  for (const auto& s : tx.exec_params(
           "SELECT b.context_id, b.feature_id, b.bin FROM context_bins b JOIN contexts x ON "
           "x.id = b.context_id WHERE x.casebase_id = $1",
           info.id)) {
    Context& context = contexts[pg::Int(s[0])];
    context.bins.resize(info.schema.state.size(), Context::kMissing);
    int index = info.StateIndex(pg::Int(s[1]));
    if (index >= 0) context.bins[static_cast<std::size_t>(index)] = static_cast<int>(pg::Int(s[2]));
  }
  for (const auto& s : tx.exec_params(
           "SELECT s.evaluation_id, s.feature_id, s.count, s.mean, s.m2, s.cycle_count, "
           "s.cycle_mean FROM evaluation_stats s JOIN evaluations v ON v.id = s.evaluation_id "
           "JOIN contexts x ON x.id = v.context_id WHERE x.casebase_id = $1",
           info.id)) {
    auto row = by_id.find(pg::Int(s[0]));
    int index = info.PerformanceIndex(pg::Int(s[1]));
    if (row == by_id.end() || index < 0) continue;
    evaluations[row->second].record.stats.features[static_cast<std::size_t>(index)] = {
        pg::Int(s[2]), pg::Double(s[3]), pg::Double(s[4]), pg::Int(s[5]), pg::Double(s[6])};
  }
  // Configuration names and hashes of the case base, in one query.
  std::map<std::int64_t, std::pair<std::string, std::string>> configurations;
  for (const auto& s : tx.exec_params(
           "SELECT c.id, n.name, c.hash FROM configurations c JOIN configuration_names n ON "
           "n.configuration_id = c.id AND n.position = 0 WHERE c.casebase_id = $1",
           info.id)) {
    configurations[pg::Int(s[0])] = {pg::Text(s[1]), pg::Text(s[2])};
  }
  std::vector<EvaluationRecord> out;
  out.reserve(evaluations.size());
  for (Row& row : evaluations) {
    const auto& configuration = configurations[row.configuration_id];
    row.record.configuration = configuration.first;
    row.record.configuration_hash = configuration.second;
    Context& context = contexts[row.context_id];
    context.bins.resize(info.schema.state.size(), Context::kMissing);
    row.record.context = context;
    out.push_back(std::move(row.record));
  }
  // Deterministic order: configuration name, context (bins in schema order), setup.
  std::sort(out.begin(), out.end(), [](const EvaluationRecord& a, const EvaluationRecord& b) {
    return std::tie(a.configuration, a.context.bins, a.setup) <
           std::tie(b.configuration, b.context.bins, b.setup);
  });
  return out;
}

Result<std::vector<EvaluationRecord>> PgStore::ListEvaluations(const std::string& casebase,
                                                               const EvaluationFilter& filter) {
  std::vector<EvaluationRecord> out;
  Status done = Transact(Mode::kRead, [&](pg::Tx& tx) -> Status {
    out.clear();
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, casebase));
    std::string configuration_hash;
    if (!filter.configuration.empty()) {
      auto ref = Configuration(tx, *info, filter.configuration);
      if (!ref) {
        return Unprocessable("unknown configuration '" + filter.configuration + "'",
                             "configuration");
      }
      configuration_hash = ref->hash;
    }
    if (filter.offset < 0) return InvalidArgument("offset must be >= 0", "offset");
    std::int64_t skipped = 0;
    for (auto& record : ReadEvaluations(tx, *info)) {
      if (!filter.setup.empty() && !SetupMatches(filter.setup, record.setup)) continue;
      if (!configuration_hash.empty() && record.configuration_hash != configuration_hash) {
        continue;
      }
      if (skipped++ < filter.offset) continue;
      if (filter.limit >= 0 && static_cast<std::int64_t>(out.size()) >= filter.limit) break;
      out.push_back(std::move(record));
    }
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return out;
}

Result<Counts> PgStore::Count(const std::string& casebase) {
  Counts counts;
  Status done = Transact(Mode::kRead, [&](pg::Tx& tx) -> Status {
    counts = Counts{};
    std::vector<std::string> names = {casebase};
    if (casebase.empty()) names = pg::ListCaseBaseNames(tx);
    for (const auto& name : names) {
      BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, name));
      pqxx::row row = tx.exec_params1(
          "SELECT (SELECT count(*) FROM behaviors WHERE casebase_id = $1), "
          "(SELECT count(*) FROM configurations WHERE casebase_id = $1), "
          "(SELECT count(*) FROM contexts WHERE casebase_id = $1), "
          "(SELECT count(*) FROM evaluations v JOIN contexts x ON x.id = v.context_id WHERE "
          "x.casebase_id = $1), "
          "(SELECT coalesce(sum(v.failures), 0) FROM evaluations v JOIN contexts x ON x.id = "
          "v.context_id WHERE x.casebase_id = $1), "
          "(SELECT count(*) FROM experiences WHERE casebase_id = $1), "
          "(SELECT count(*) FROM aggregates WHERE casebase_id = $1)",
          info->id);
      counts.behaviors += pg::Int(row[0]);
      counts.configurations += pg::Int(row[1]);
      counts.contexts += pg::Int(row[2]);
      counts.evaluations += pg::Int(row[3]);
      counts.failures += pg::Int(row[4]);
      counts.experiences += pg::Int(row[5]);
      counts.aggregates += pg::Int(row[6]);
    }
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return counts;
}

}  // namespace bblib
