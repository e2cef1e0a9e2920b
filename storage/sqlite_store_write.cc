// SqliteStore: write batches (and their pending evaluations), recording experiences, Apply
// (import and merge) and Forget.
#include <algorithm>
#include <exception>
#include <set>
#include <utility>

#include "storage/contribution_writer.h"
#include "storage/evaluation_table.h"
#include "storage/sqlite_store.h"
#include "storage/transaction.h"

namespace bblib {

Result<std::vector<Status>> SqliteStore::WriteBatch(
    const std::vector<std::function<Status(Store&)>>& ops) {
  std::size_t i = 0;
  return WriteBatchFrom([&]() { return i < ops.size() ? &ops[i++] : nullptr; });
}

Result<std::vector<Status>> SqliteStore::WriteBatchFrom(const BatchSource& next) {
  BBLIB_RETURN_IF_ERROR(RequireWritable());
  bool outermost = !connection_->InTransaction();
  BBLIB_ASSIGN_OR_RETURN(WriteScope batch, WriteScope::Begin(connection_.get()));
  // The per-batch shortcuts (sqlite_store.h) hold only inside this transaction.
  struct BatchState {
    SqliteStore* store;
    bool active;
    ~BatchState() {
      if (!active) return;
      store->pending_.Clear();  // written before the commit, or rolled back with the batch
      store->in_batch_ = false;
      store->batch_version_checked_ = false;
      store->next_contribution_id_ = 0;
    }
  } state{this, outermost};
  if (outermost) {
    pending_.Clear();
    in_batch_ = true;
    batch_version_checked_ = false;
    next_contribution_id_ = 0;
  }
  std::vector<Status> results;
  while (const std::function<Status(Store&)>* op = next()) {
    BBLIB_ASSIGN_OR_RETURN(WriteScope savepoint, WriteScope::Begin(connection_.get()));
    // A failed op's savepoint rolls back its rows; the guard undoes its pending evaluations.
    PendingEvaluations::Guard pending(&pending_);
    Status status;
    try {
      status = (*op)(*this);
    } catch (const std::exception& e) {
      status = Internal(std::string("a batch operation threw: ") + e.what());
    }
    if (status.ok()) status = savepoint.Commit();
    if (status.ok()) {
      pending.Keep();
      if (outermost) pending_.Settle();  // only the whole batch can fail from here on
    }
    results.push_back(std::move(status));
  }
  // Every touched evaluation once, with what all the operations did to it.
  if (outermost) BBLIB_RETURN_IF_ERROR(FlushPendingEvaluations());
  BBLIB_RETURN_IF_ERROR(batch.Commit());
  return results;
}

Status SqliteStore::FlushPendingEvaluations() {
  if (pending_.empty()) return Status::Ok();
  return pending_.Flush(connection_.get(), [this](std::int64_t casebase_id,
                                                  const EvaluationKey& key,
                                                  const PendingEvaluations::Entry& entry) {
    // The rows now hold the entry (a rollback drops this cache, as for any write).
    EvaluationCache& cache = evaluations_[casebase_id];
    if (cache.size() >= kMaxCachedEvaluations) cache.clear();
    cache[key] = {entry.id, entry.stats};
  });
}

Result<RecordReport> SqliteStore::RecordExperiences(const std::string& casebase,
                                                    const std::vector<Experience>& experiences) {
  BBLIB_RETURN_IF_ERROR(RequireWritable());
  BBLIB_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(casebase));
  std::int64_t now = NowMs();  // the commit time of the whole batch
  PendingEvaluations::Guard pending(&pending_);  // undoes Finish's entries if the commit fails
  ContributionWriter writer(connection_.get(), info, &contexts_[info->id],
                            &evaluations_[info->id], in_batch_ ? &pending_ : nullptr);
  BBLIB_RETURN_IF_ERROR(writer.Start(in_batch_ ? next_contribution_id_ : 0));
  RecordReport report;
  for (std::size_t i = 0; i < experiences.size(); ++i) {
    const Experience& e = experiences[i];
    Status valid = e.Validate(info->schema, true);
    if (!valid.ok()) return valid.With("index", std::to_string(i));
    BBLIB_ASSIGN_OR_RETURN(auto configuration, Configuration(*info, e.configuration));
    if (!configuration) {
      return Status(StatusCode::kUnprocessable,
                    "unknown configuration '" + e.configuration + "' in case base '" +
                        casebase + "'",
                    {{"field", "/configuration"}, {"index", std::to_string(i)}});
    }
    const std::string& origin = e.origin.empty() ? uuid_ : e.origin;
    std::string digest = e.ContentDigest(info->schema, configuration->hash);
    BBLIB_ASSIGN_OR_RETURN(bool stored,
                           writer.AddExperience(e, origin, now, *configuration, digest, i));
    ++(stored ? report.stored : report.duplicates);
  }
  BBLIB_ASSIGN_OR_RETURN(report.evaluations, writer.Finish());
  BBLIB_RETURN_IF_ERROR(scope.Commit());
  pending.Keep();
  if (in_batch_) next_contribution_id_ = writer.next_id();
  return report;
}

Result<ApplyReport> SqliteStore::Apply(const LibraryContent& content) {
  BBLIB_RETURN_IF_ERROR(RequireWritable());
  next_contribution_id_ = 0;  // Apply adds contributions under ids of its own
  PendingEvaluations::Guard pending(&pending_);  // undoes what a failing case base left there
  BBLIB_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  ApplyReport report;
  std::set<std::string> seen;
  for (const CaseBaseContent& casebase : content.casebases) {
    if (!seen.insert(casebase.schema.name).second) {
      return Unprocessable("case base '" + casebase.schema.name + "' appears twice",
                           "/casebases");
    }
    BBLIB_ASSIGN_OR_RETURN(report, ApplyCaseBase(casebase, std::move(report)));
  }
  BBLIB_RETURN_IF_ERROR(scope.Commit());
  pending.Keep();
  return report;
}

Result<ApplyReport> SqliteStore::ApplyCaseBase(const CaseBaseContent& content,
                                               ApplyReport report) {
  const std::string& name = content.schema.name;
  std::string where = "case base '" + name + "'";
  // The case base: created when missing, otherwise its schema must be the same.
  Result<const CaseBaseInfo*> found = CaseBase(name);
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
    BBLIB_RETURN_IF_ERROR(InsertCaseBase(connection_.get(), content.schema));
  }
  BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(name));

  // Behaviors and configurations by content; names inside the content resolve to it first.
  LocalNames behaviors;
  for (std::size_t i = 0; i < content.behaviors.size(); ++i) {
    const Behavior& behavior = content.behaviors[i];
    std::int64_t id = 0;
    Result<PutReport> put = PutBehaviorRow(connection_.get(), *info, behavior, NamePolicy::kRename, &id);
    if (!put.ok()) {
      return put.status().Prefixed(where + ": behavior '" + behavior.name + "'")
          .With("index", std::to_string(i));
    }
    if (put->created) ++report.behaviors_added;
    if (put->renamed) report.renames.push_back(name + ": behavior " + behavior.name + " -> " + put->name);
    behaviors[behavior.name] = id;
    for (const auto& alias : behavior.aliases) behaviors.emplace(alias, id);
  }
  LocalNames configurations;
  for (std::size_t i = 0; i < content.configurations.size(); ++i) {
    const ConfigurationSpec& spec = content.configurations[i];
    std::int64_t id = 0;
    Result<PutReport> put = PutConfigurationRow(connection_.get(), *info, spec,
                                                NamePolicy::kRename, &behaviors, &id);
    if (!put.ok()) {
      return put.status().Prefixed(where + ": configuration '" + spec.name + "'")
          .With("index", std::to_string(i));
    }
    if (put->created) ++report.configurations_added;
    if (put->renamed) {
      report.renames.push_back(name + ": configuration " + spec.name + " -> " + put->name);
    }
    configurations[spec.name] = id;
    for (const auto& alias : spec.aliases) configurations.emplace(alias, id);
  }
  auto resolve = [&](const std::string& configuration,
                     const std::string& index) -> Result<ConfigRef> {
    auto local = configurations.find(configuration);
    if (local != configurations.end()) return ConfigurationRef(connection_.get(), local->second);
    BBLIB_ASSIGN_OR_RETURN(auto ref, Configuration(*info, configuration));
    if (!ref) {
      return Status(StatusCode::kUnprocessable,
                    where + ": unknown configuration '" + configuration + "'",
                    {{"field", "/configuration"}, {"index", index}});
    }
    return *ref;
  };

  // Contributions, copied by their keys.
  std::int64_t now = NowMs();
  ContributionWriter writer(connection_.get(), info, &contexts_[info->id],
                            &evaluations_[info->id], in_batch_ ? &pending_ : nullptr);
  BBLIB_RETURN_IF_ERROR(writer.Start());
  for (std::size_t i = 0; i < content.experiences.size(); ++i) {
    const Experience& e = content.experiences[i];
    std::string index = std::to_string(i);
    Status valid = e.Validate(info->schema, false);
    if (!valid.ok()) return valid.Prefixed(where + ": experience").With("index", index);
    BBLIB_ASSIGN_OR_RETURN(ConfigRef configuration, resolve(e.configuration, index));
    const std::string& origin = e.origin.empty() ? uuid_ : e.origin;
    std::int64_t committed = e.committed_at_ms != 0 ? e.committed_at_ms : now;
    std::string digest = e.ContentDigest(info->schema, configuration.hash);
    BBLIB_ASSIGN_OR_RETURN(bool stored, writer.AddExperience(e, origin, committed, configuration,
                                                             digest, i));
    ++(stored ? report.experiences_added : report.duplicates);
  }
  for (std::size_t i = 0; i < content.aggregates.size(); ++i) {
    Aggregate a = content.aggregates[i];
    std::string index = std::to_string(i);
    Status valid = a.Validate(info->schema);
    if (!valid.ok()) return valid.Prefixed(where + ": aggregate").With("index", index);
    BBLIB_ASSIGN_OR_RETURN(ConfigRef configuration, resolve(a.configuration, index));
    if (a.committed_at_ms == 0) a.committed_at_ms = now;
    BBLIB_ASSIGN_OR_RETURN(bool stored, writer.AddAggregate(a, configuration, i));
    ++(stored ? report.aggregates_added : report.duplicates);
  }
  BBLIB_ASSIGN_OR_RETURN(auto touched, writer.Finish());
  report.contexts_added += writer.contexts_added();
  report.evaluations_added += writer.evaluations_added();
  for (auto& record : touched) report.evaluations.push_back(std::move(record));
  return report;
}

Result<ForgetReport> SqliteStore::Forget(const std::string& casebase, const std::string& source) {
  BBLIB_RETURN_IF_ERROR(RequireWritable());
  if (source.empty()) return InvalidArgument("forget needs a source name", "/source");
  // Recomputes and rewrites evaluation rows: the batch's pending ones first go into them.
  BBLIB_RETURN_IF_ERROR(FlushPendingEvaluations());
  BBLIB_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(casebase));
  evaluations_.erase(info->id);  // rows below are recomputed or deleted
  ForgetReport report;
  std::set<std::int64_t> touched;
  for (const char* sql :
       {"SELECT DISTINCT evaluation_id FROM experiences WHERE casebase_id = ? AND source = ?",
        "SELECT DISTINCT evaluation_id FROM aggregates WHERE casebase_id = ? AND source = ?"}) {
    BBLIB_ASSIGN_OR_RETURN(Statement stmt, connection_->Prepare(sql));
    stmt.Bind(1, info->id).Bind(2, source);
    while (true) {
      BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
      if (!row) break;
      touched.insert(stmt.Int(0));
    }
  }
  std::int64_t* counters[] = {&report.experiences_removed, &report.aggregates_removed};
  const char* deletes[] = {"DELETE FROM experiences WHERE casebase_id = ? AND source = ?",
                           "DELETE FROM aggregates WHERE casebase_id = ? AND source = ?"};
  for (int k = 0; k < 2; ++k) {
    BBLIB_ASSIGN_OR_RETURN(Statement stmt, connection_->Prepare(deletes[k]));
    stmt.Bind(1, info->id).Bind(2, source);
    BBLIB_RETURN_IF_ERROR(stmt.Run());
    *counters[k] = sqlite3_changes64(connection_->get());
  }
  for (std::int64_t id : touched) {
    BBLIB_ASSIGN_OR_RETURN(EvaluationStats stats, RecomputeEvaluation(connection_.get(), *info, id));
    if (stats.n == 0) {
      BBLIB_RETURN_IF_ERROR(DeleteEvaluation(connection_.get(), id));
      ++report.evaluations_removed;
      continue;
    }
    BBLIB_RETURN_IF_ERROR(SaveEvaluation(connection_.get(), *info, id, stats));
    ++report.evaluations_recomputed;
    BBLIB_ASSIGN_OR_RETURN(Statement stmt,
                           connection_->Prepare("SELECT configuration_id, context_id, setup FROM "
                                                "evaluations WHERE id = ?"));
    stmt.Bind(1, id);
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) return Internal("recomputed evaluation vanished");
    BBLIB_ASSIGN_OR_RETURN(ConfigRef configuration, ConfigurationRef(connection_.get(), stmt.Int(0)));
    BBLIB_ASSIGN_OR_RETURN(Context context, LoadContext(connection_.get(), *info, stmt.Int(1)));
    report.evaluations.push_back(
        {configuration.name, configuration.hash, std::move(context), stmt.Text(2), stats});
  }
  BBLIB_RETURN_IF_ERROR(scope.Commit());
  return report;
}

}  // namespace bblib
