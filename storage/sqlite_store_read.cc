// SqliteStore: Read (everything, sorted), ListEvaluations and Count.
#include <algorithm>
#include <cmath>
#include <tuple>
#include <type_traits>
#include <utility>

#include "storage/evaluation_table.h"
#include "storage/experience_values.h"
#include "storage/sqlite_store.h"
#include "storage/transaction.h"

namespace bblib {

namespace {

// Runs `sql` bound to the case base id and calls `row` for each result row; a `row` that
// returns a Status stops at the first error and returns it.
template <typename Row>
Status ForEachRow(Connection* connection, const char* sql, std::int64_t casebase_id, Row row) {
  BBLIB_ASSIGN_OR_RETURN(Statement stmt, connection->Prepare(sql));
  stmt.Bind(1, casebase_id);
  while (true) {
    BBLIB_ASSIGN_OR_RETURN(bool more, stmt.Step());
    if (!more) return Status::Ok();
    if constexpr (std::is_same_v<decltype(row(stmt)), Status>) {
      BBLIB_RETURN_IF_ERROR(row(stmt));
    } else {
      row(stmt);
    }
  }
}

}  // namespace

Result<CaseBaseContent> SqliteStore::ReadCaseBase(const CaseBaseInfo& info) {
  Connection* c = connection_.get();
  CaseBaseContent content;
  content.schema = info.schema;
  BBLIB_ASSIGN_OR_RETURN(content.behaviors, ReadBehaviors(c, info.id));
  BBLIB_ASSIGN_OR_RETURN(content.configurations, ReadConfigurations(c, info.id));
  std::size_t state_width = info.schema.state.size();
  std::size_t performance_width = info.schema.performance.size();

  // Experiences by (origin, experience_id), their values from the row (experience_values.h).
  std::vector<std::pair<double, double>> performance;
  BBLIB_RETURN_IF_ERROR(ForEachRow(
      c,
      "SELECT e.state, e.performance, e.origin, e.experience_id, n.name, e.setup, e.source, "
      "e.outcome, e.committed_at_ms FROM experiences e JOIN configuration_names n ON "
      "n.configuration_id = e.configuration_id AND n.position = 0 WHERE e.casebase_id = ? "
      "ORDER BY e.origin, e.experience_id",
      info.id, [&](Statement& s) -> Status {
        Experience e;
        e.origin = s.Text(2);
        e.experience_id = s.Text(3);
        e.configuration = s.Text(4);
        e.setup = s.Text(5);
        e.source = s.Text(6);
        e.outcome = s.Text(7) == "failure" ? Outcome::kFailure : Outcome::kOk;
        e.committed_at_ms = s.Int(8);
        Status values = DecodeStateValues(s.Blob(0), state_width, &e.state);
        if (values.ok()) values = DecodePerformanceValues(s.Blob(1), performance_width,
                                                          &performance);
        if (!values.ok()) {
          return values.Prefixed(CorruptExperience(c->display(), e.origin, e.experience_id));
        }
        e.performance.resize(performance_width);
        for (std::size_t i = 0; i < performance_width; ++i) {
          e.performance[i] = {performance[i].first, performance[i].second};
        }
        content.experiences.push_back(std::move(e));
        return Status::Ok();
      }));

  // Aggregates by digest.
  std::vector<std::pair<std::int64_t, std::int64_t>> aggregate_rows;  // (id, context id)
  BBLIB_RETURN_IF_ERROR(ForEachRow(
      c,
      "SELECT a.id, a.digest, n.name, a.setup, a.source, a.context_id, a.n, a.failures, "
      "a.committed_at_ms FROM aggregates a JOIN configuration_names n ON n.configuration_id = "
      "a.configuration_id AND n.position = 0 WHERE a.casebase_id = ? ORDER BY a.digest",
      info.id, [&](Statement& s) {
        Aggregate a;
        a.digest = s.Text(1);
        a.configuration = s.Text(2);
        a.setup = s.Text(3);
        a.source = s.Text(4);
        a.stats.n = s.Int(6);
        a.stats.failures = s.Int(7);
        a.committed_at_ms = s.Int(8);
        aggregate_rows.emplace_back(s.Int(0), s.Int(5));
        content.aggregates.push_back(std::move(a));
      }));
  for (std::size_t i = 0; i < aggregate_rows.size(); ++i) {
    Aggregate& a = content.aggregates[i];
    BBLIB_ASSIGN_OR_RETURN(a.context, LoadContext(c, info, aggregate_rows[i].second));
    BBLIB_ASSIGN_OR_RETURN(a.stats.features, LoadAggregateFeatures(c, info, aggregate_rows[i].first));
  }
  return content;
}

Result<LibraryContent> SqliteStore::Read(const std::string& casebase) {
  BBLIB_ASSIGN_OR_RETURN(ReadScope scope, ReadScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  std::vector<std::string> names = {casebase};
  if (casebase.empty()) {
    BBLIB_ASSIGN_OR_RETURN(names, ListCaseBaseNames(connection_.get()));
  }
  LibraryContent content;
  for (const auto& name : names) {
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(name));
    BBLIB_ASSIGN_OR_RETURN(CaseBaseContent one, ReadCaseBase(*info));
    content.casebases.push_back(std::move(one));
  }
  return content;
}

Result<std::vector<EvaluationRecord>> SqliteStore::ReadEvaluations(const CaseBaseInfo& info) {
  Connection* c = connection_.get();
  struct Row {
    std::int64_t id, configuration_id, context_id;
    EvaluationRecord record;
  };
  std::vector<Row> evaluations;
  BBLIB_RETURN_IF_ERROR(ForEachRow(
      c,
      "SELECT v.id, v.configuration_id, v.context_id, v.setup, v.n, v.failures, v.stats FROM "
      "evaluations v JOIN contexts x ON x.id = v.context_id WHERE x.casebase_id = ?",
      info.id, [&](Statement& s) -> Status {
        Row row{s.Int(0), s.Int(1), s.Int(2), {}};
        row.record.setup = s.Text(3);
        row.record.stats.n = s.Int(4);
        row.record.stats.failures = s.Int(5);
        Status decoded = DecodeFeatureStats(s.Blob(6), info.schema.performance.size(),
                                            &row.record.stats.features);
        if (!decoded.ok()) return decoded.Prefixed(CorruptEvaluation(c->display(), row.id));
        evaluations.push_back(std::move(row));
        return Status::Ok();
      }));
  std::map<std::int64_t, Context> contexts;
  BBLIB_RETURN_IF_ERROR(ForEachRow(
      c,
      "SELECT b.context_id, b.feature_id, b.bin FROM context_bins b JOIN contexts x ON x.id = "
      "b.context_id WHERE x.casebase_id = ?",
      info.id, [&](Statement& s) {
        Context& context = contexts[s.Int(0)];
        context.bins.resize(info.schema.state.size(), Context::kMissing);
        int index = info.StateIndex(s.Int(1));
        if (index >= 0) context.bins[static_cast<std::size_t>(index)] = static_cast<int>(s.Int(2));
      }));
  std::map<std::int64_t, ConfigRef> configurations;
  std::vector<EvaluationRecord> out;
  out.reserve(evaluations.size());
  for (Row& row : evaluations) {
    auto found = configurations.find(row.configuration_id);
    if (found == configurations.end()) {
      BBLIB_ASSIGN_OR_RETURN(ConfigRef ref, ConfigurationRef(c, row.configuration_id));
      found = configurations.emplace(row.configuration_id, std::move(ref)).first;
    }
    row.record.configuration = found->second.name;
    row.record.configuration_hash = found->second.hash;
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

Result<std::vector<EvaluationRecord>> SqliteStore::ListEvaluations(
    const std::string& casebase, const EvaluationFilter& filter) {
  BBLIB_RETURN_IF_ERROR(FlushPendingEvaluations());  // inside a batch: rows as its ops left them
  BBLIB_ASSIGN_OR_RETURN(ReadScope scope, ReadScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(casebase));
  std::string configuration_hash;
  if (!filter.configuration.empty()) {
    BBLIB_ASSIGN_OR_RETURN(auto ref, Configuration(*info, filter.configuration));
    if (!ref) {
      return Unprocessable("unknown configuration '" + filter.configuration + "'",
                           "configuration");
    }
    configuration_hash = ref->hash;
  }
  if (filter.offset < 0) return InvalidArgument("offset must be >= 0", "offset");
  BBLIB_ASSIGN_OR_RETURN(auto all, ReadEvaluations(*info));
  std::vector<EvaluationRecord> out;
  std::int64_t skipped = 0;
  for (auto& record : all) {
    if (!filter.setup.empty() && !SetupMatches(filter.setup, record.setup)) continue;
    if (!configuration_hash.empty() && record.configuration_hash != configuration_hash) continue;
    if (skipped++ < filter.offset) continue;
    if (filter.limit >= 0 && static_cast<std::int64_t>(out.size()) >= filter.limit) break;
    out.push_back(std::move(record));
  }
  return out;
}

Result<Counts> SqliteStore::Count(const std::string& casebase) {
  BBLIB_RETURN_IF_ERROR(FlushPendingEvaluations());  // failures are summed from the rows
  BBLIB_ASSIGN_OR_RETURN(ReadScope scope, ReadScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  std::vector<std::string> names = {casebase};
  if (casebase.empty()) {
    BBLIB_ASSIGN_OR_RETURN(names, ListCaseBaseNames(connection_.get()));
  }
  Counts counts;
  for (const auto& name : names) {
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(name));
    struct Query {
      const char* sql;
      std::int64_t* count;
      std::int64_t* sum;
    };
    const Query queries[] = {
        {"SELECT count(*), 0 FROM behaviors WHERE casebase_id = ?", &counts.behaviors, nullptr},
        {"SELECT count(*), 0 FROM configurations WHERE casebase_id = ?", &counts.configurations,
         nullptr},
        {"SELECT count(*), 0 FROM contexts WHERE casebase_id = ?", &counts.contexts, nullptr},
        {"SELECT count(*), coalesce(sum(v.failures), 0) FROM evaluations v JOIN contexts x ON "
         "x.id = v.context_id WHERE x.casebase_id = ?",
         &counts.evaluations, &counts.failures},
        {"SELECT count(*), 0 FROM experiences WHERE casebase_id = ?", &counts.experiences,
         nullptr},
        {"SELECT count(*), 0 FROM aggregates WHERE casebase_id = ?", &counts.aggregates, nullptr},
    };
    for (const Query& q : queries) {
      BBLIB_RETURN_IF_ERROR(ForEachRow(connection_.get(), q.sql, info->id, [&](Statement& s) {
        *q.count += s.Int(0);
        if (q.sum != nullptr) *q.sum += s.Int(1);
      }));
    }
  }
  return counts;
}

}  // namespace bblib
