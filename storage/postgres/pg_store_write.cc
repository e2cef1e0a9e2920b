// PgStore: case bases, schema growth, behaviors and configurations, recording experiences,
// Apply (import and merge) and Forget.
#include <set>
#include <utility>

#include "storage/postgres/pg_casebase.h"
#include "storage/postgres/pg_content.h"
#include "storage/postgres/pg_contribution_writer.h"
#include "storage/postgres/pg_evaluations.h"
#include "storage/postgres/pg_store.h"
#include "storage/sqlite_store.h"

namespace bblib {

Status PgStore::CreateCaseBase(const Schema& schema) {
  BBLIB_RETURN_IF_ERROR(schema.Validate());
  return Transact(Mode::kWrite, [&](pg::Tx& tx) -> Status {
    if (pg::CaseBaseRevision(tx, schema.name)) {
      return Conflict("case base '" + schema.name + "' already exists");
    }
    pg::InsertCaseBase(tx, schema);
    return Status::Ok();
  });
}

Status PgStore::AddFeature(const std::string& casebase, const StateFeature* state,
                           const PerformanceFeature* performance) {
  return Transact(Mode::kWrite, [&](pg::Tx& tx) -> Status {
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, casebase));
    // The grown schema must validate as a whole (names unique across both feature kinds).
    Schema grown = info->schema;
    int position = 0;
    if (state != nullptr) {
      position = static_cast<int>(grown.state.size());
      grown.state.push_back(*state);
    } else {
      position = static_cast<int>(grown.performance.size());
      grown.performance.push_back(*performance);
    }
    BBLIB_RETURN_IF_ERROR(grown.Validate());
    std::int64_t id = info->id;
    casebases_.erase(casebase);  // the cached schema is about to change
    pg::AppendFeature(tx, id, position, state, performance, nullptr);
    return Status::Ok();
  });
}

Status PgStore::AddStateFeature(const std::string& casebase, const StateFeature& feature) {
  return AddFeature(casebase, &feature, nullptr);
}

Status PgStore::AddPerformanceFeature(const std::string& casebase,
                                      const PerformanceFeature& feature) {
  return AddFeature(casebase, nullptr, &feature);
}

Result<PutReport> PgStore::PutBehavior(const std::string& casebase, const Behavior& behavior,
                                       NamePolicy policy) {
  PutReport report;
  Status done = Transact(Mode::kWrite, [&](pg::Tx& tx) -> Status {
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, casebase));
    std::int64_t id = 0;
    BBLIB_ASSIGN_OR_RETURN(report, pg::PutBehaviorRow(tx, *info, behavior, policy, &id));
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return report;
}

Result<PutReport> PgStore::PutConfiguration(const std::string& casebase,
                                            const ConfigurationSpec& configuration,
                                            NamePolicy policy) {
  PutReport report;
  Status done = Transact(Mode::kWrite, [&](pg::Tx& tx) -> Status {
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, casebase));
    std::int64_t id = 0;
    BBLIB_ASSIGN_OR_RETURN(report, pg::PutConfigurationRow(tx, *info, configuration, policy,
                                                           nullptr, &id));
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return report;
}

Result<RecordReport> PgStore::RecordExperiences(const std::string& casebase,
                                                const std::vector<Experience>& experiences) {
  RecordReport report;
  Status done = Transact(Mode::kWrite, [&](pg::Tx& tx) -> Status {
    report = RecordReport{};
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, casebase));
    std::int64_t now = NowMs();  // the commit time of the whole batch
    pg::ContributionWriter writer(tx, info, &contexts_[info->id]);
    std::vector<std::pair<std::string, std::string>> keys;
    for (const Experience& e : experiences) {
      keys.emplace_back(e.origin.empty() ? uuid_ : e.origin, e.experience_id);
    }
    writer.Prefetch(keys);
    // Checks first (in index order, so the first problem is the one reported), then the
    // contexts and evaluations of the new experiences in a few statements, then the rows.
    struct Planned {
      ConfigRef configuration;
      std::string digest;
      bool fresh = false;
    };
    std::vector<Planned> plan(experiences.size());
    std::vector<pg::ContributionWriter::Key> touched;
    for (std::size_t i = 0; i < experiences.size(); ++i) {
      const Experience& e = experiences[i];
      Status valid = e.Validate(info->schema, true);
      if (!valid.ok()) return valid.With("index", std::to_string(i));
      auto configuration = Configuration(tx, *info, e.configuration);
      if (!configuration) {
        return Status(StatusCode::kUnprocessable,
                      "unknown configuration '" + e.configuration + "' in case base '" +
                          casebase + "'",
                      {{"field", "/configuration"}, {"index", std::to_string(i)}});
      }
      plan[i].configuration = *configuration;
      plan[i].digest = e.ContentDigest(info->schema, configuration->hash);
      BBLIB_ASSIGN_OR_RETURN(plan[i].fresh, writer.CheckExperience(keys[i].first,
                                                                   e.experience_id,
                                                                   plan[i].digest, i));
      if (plan[i].fresh) {
        touched.push_back(
            {*configuration, Context::Discretize(info->schema, e.state), e.setup});
      }
    }
    writer.Preload(touched);
    for (std::size_t i = 0; i < experiences.size(); ++i) {
      if (!plan[i].fresh) {
        ++report.duplicates;
        continue;
      }
      writer.AppendExperience(experiences[i], keys[i].first, now, plan[i].configuration,
                              plan[i].digest);
      ++report.stored;
    }
    report.evaluations = writer.Finish();
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return report;
}

Result<ApplyReport> PgStore::Apply(const LibraryContent& content) {
  ApplyReport report;
  Status done = Transact(Mode::kWrite, [&](pg::Tx& tx) -> Status {
    report = ApplyReport{};
    std::set<std::string> seen;
    for (const CaseBaseContent& casebase : content.casebases) {
      if (!seen.insert(casebase.schema.name).second) {
        return Unprocessable("case base '" + casebase.schema.name + "' appears twice",
                             "/casebases");
      }
      BBLIB_RETURN_IF_ERROR(ApplyCaseBase(tx, casebase, &report));
    }
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return report;
}

Status PgStore::ApplyCaseBase(pg::Tx& tx, const CaseBaseContent& content, ApplyReport* report) {
  const std::string& name = content.schema.name;
  std::string where = "case base '" + name + "'";
  // The case base: created when missing, otherwise its schema must be the same.
  Result<const CaseBaseInfo*> found = CaseBase(tx, name);
  if (!found.ok() && found.status().code() != StatusCode::kNotFound) return found.status();
  if (found.ok()) {
    const Schema& have = (*found)->schema;
    if (!(have == content.schema)) {
      std::string differences;
      for (const auto& difference : have.Differences(content.schema)) {
        differences += (differences.empty() ? "" : "; ") + difference;
      }
      return Unprocessable(where + " exists with another schema (library vs incoming): " +
                               differences,
                           "/casebases/" + name + "/schema");
    }
  } else {
    BBLIB_RETURN_IF_ERROR(content.schema.Validate().Prefixed(where));
    pg::InsertCaseBase(tx, content.schema);
  }
  BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, name));

  // Behaviors and configurations by content; names inside the content resolve to it first.
  LocalNames behaviors;
  for (std::size_t i = 0; i < content.behaviors.size(); ++i) {
    const Behavior& behavior = content.behaviors[i];
    std::int64_t id = 0;
    Result<PutReport> put = pg::PutBehaviorRow(tx, *info, behavior, NamePolicy::kRename, &id);
    if (!put.ok()) {
      return put.status()
          .Prefixed(where + ": behavior '" + behavior.name + "'")
          .With("index", std::to_string(i));
    }
    if (put->created) ++report->behaviors_added;
    if (put->renamed) {
      report->renames.push_back(name + ": behavior " + behavior.name + " -> " + put->name);
    }
    behaviors[behavior.name] = id;
    for (const auto& alias : behavior.aliases) behaviors.emplace(alias, id);
  }
  LocalNames configurations;
  for (std::size_t i = 0; i < content.configurations.size(); ++i) {
    const ConfigurationSpec& spec = content.configurations[i];
    std::int64_t id = 0;
    Result<PutReport> put =
        pg::PutConfigurationRow(tx, *info, spec, NamePolicy::kRename, &behaviors, &id);
    if (!put.ok()) {
      return put.status()
          .Prefixed(where + ": configuration '" + spec.name + "'")
          .With("index", std::to_string(i));
    }
    if (put->created) ++report->configurations_added;
    if (put->renamed) {
      report->renames.push_back(name + ": configuration " + spec.name + " -> " + put->name);
    }
    configurations[spec.name] = id;
    for (const auto& alias : spec.aliases) configurations.emplace(alias, id);
  }
  auto resolve = [&](const std::string& configuration,
                     const std::string& index) -> Result<ConfigRef> {
    auto local = configurations.find(configuration);
    if (local != configurations.end()) return pg::ConfigurationRef(tx, local->second);
    auto ref = Configuration(tx, *info, configuration);
    if (!ref) {
      return Status(StatusCode::kUnprocessable,
                    where + ": unknown configuration '" + configuration + "'",
                    {{"field", "/configuration"}, {"index", index}});
    }
    return *ref;
  };

  // Contributions, copied by their keys.
  std::int64_t now = NowMs();
  pg::ContributionWriter writer(tx, info, &contexts_[info->id]);
  std::vector<std::pair<std::string, std::string>> keys;
  for (const Experience& e : content.experiences) {
    keys.emplace_back(e.origin.empty() ? uuid_ : e.origin, e.experience_id);
  }
  writer.Prefetch(keys);
  // As RecordExperiences: checks in index order, then contexts and evaluations together.
  std::vector<std::pair<ConfigRef, std::string>> plan(content.experiences.size());
  std::vector<bool> fresh(content.experiences.size(), false);
  std::vector<pg::ContributionWriter::Key> touched;
  for (std::size_t i = 0; i < content.experiences.size(); ++i) {
    const Experience& e = content.experiences[i];
    std::string index = std::to_string(i);
    Status valid = e.Validate(info->schema, false);
    if (!valid.ok()) return valid.Prefixed(where + ": experience").With("index", index);
    BBLIB_ASSIGN_OR_RETURN(ConfigRef configuration, resolve(e.configuration, index));
    std::string digest = e.ContentDigest(info->schema, configuration.hash);
    BBLIB_ASSIGN_OR_RETURN(bool is_new,
                           writer.CheckExperience(keys[i].first, e.experience_id, digest, i));
    fresh[i] = is_new;
    if (is_new) {
      touched.push_back({configuration, Context::Discretize(info->schema, e.state), e.setup});
    }
    plan[i] = {std::move(configuration), std::move(digest)};
  }
  writer.Preload(touched);
  for (std::size_t i = 0; i < content.experiences.size(); ++i) {
    if (!fresh[i]) {
      ++report->duplicates;
      continue;
    }
    const Experience& e = content.experiences[i];
    std::int64_t committed = e.committed_at_ms != 0 ? e.committed_at_ms : now;
    writer.AppendExperience(e, keys[i].first, committed, plan[i].first, plan[i].second);
    ++report->experiences_added;
  }
  for (std::size_t i = 0; i < content.aggregates.size(); ++i) {
    Aggregate a = content.aggregates[i];
    std::string index = std::to_string(i);
    Status valid = a.Validate(info->schema);
    if (!valid.ok()) return valid.Prefixed(where + ": aggregate").With("index", index);
    BBLIB_ASSIGN_OR_RETURN(ConfigRef configuration, resolve(a.configuration, index));
    if (a.committed_at_ms == 0) a.committed_at_ms = now;
    BBLIB_ASSIGN_OR_RETURN(bool stored, writer.AddAggregate(a, configuration, i));
    ++(stored ? report->aggregates_added : report->duplicates);
  }
  auto records = writer.Finish();
  report->contexts_added += writer.contexts_added();
  report->evaluations_added += writer.evaluations_added();
  for (auto& record : records) report->evaluations.push_back(std::move(record));
  return Status::Ok();
}

Result<ForgetReport> PgStore::Forget(const std::string& casebase, const std::string& source) {
  if (read_only_) return FailedPrecondition(display_ + " is open read-only");
  if (source.empty()) return InvalidArgument("forget needs a source name", "/source");
  ForgetReport report;
  Status done = Transact(Mode::kWrite, [&](pg::Tx& tx) -> Status {
    report = ForgetReport{};
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(tx, casebase));
    std::set<std::int64_t> touched;
    for (const auto& row : tx.exec_params(
             "SELECT evaluation_id FROM experiences WHERE casebase_id = $1 AND source = $2 UNION "
             "SELECT evaluation_id FROM aggregates WHERE casebase_id = $1 AND source = $2",
             info->id, source)) {
      touched.insert(pg::Int(row[0]));
    }
    report.experiences_removed = static_cast<std::int64_t>(
        tx.exec_params("DELETE FROM experiences WHERE casebase_id = $1 AND source = $2",
                       info->id, source)
            .affected_rows());
    report.aggregates_removed = static_cast<std::int64_t>(
        tx.exec_params("DELETE FROM aggregates WHERE casebase_id = $1 AND source = $2", info->id,
                       source)
            .affected_rows());
    for (std::int64_t id : touched) {
      EvaluationStats stats = pg::RecomputeEvaluation(tx, *info, id);
      if (stats.n == 0) {
        pg::DeleteEvaluation(tx, id);
        ++report.evaluations_removed;
        continue;
      }
      pg::SaveEvaluation(tx, *info, id, stats);
      ++report.evaluations_recomputed;
      pqxx::row row = tx.exec_params1(
          "SELECT configuration_id, context_id, setup FROM evaluations WHERE id = $1", id);
      BBLIB_ASSIGN_OR_RETURN(ConfigRef configuration,
                             pg::ConfigurationRef(tx, pg::Int(row[0])));
      Context context = pg::LoadContext(tx, *info, pg::Int(row[1]));
      report.evaluations.push_back(
          {configuration.name, configuration.hash, std::move(context), pg::Text(row[2]), stats});
    }
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return report;
}

}  // namespace bblib
