#include "storage/contribution_writer.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/canonical.h"
#include "core/sha256.h"
#include "storage/experience_values.h"

namespace bblib {

namespace {

constexpr const char* kLastContributionId =
    "SELECT max(coalesce((SELECT max(id) FROM experiences), 0), "
    "coalesce((SELECT max(id) FROM aggregates), 0))";
constexpr const char* kFindExperience =
    "SELECT digest FROM experiences WHERE casebase_id = ? AND origin = ? AND experience_id = ?";
constexpr const char* kInsertExperience =
    "INSERT INTO experiences (id, casebase_id, origin, experience_id, digest, configuration_id, "
    "setup, source, outcome, committed_at_ms, evaluation_id, state, performance) "
    "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) "
    "ON CONFLICT (casebase_id, origin, experience_id) DO NOTHING";

}  // namespace

std::string AggregateContentDigest(const Schema& schema, const Aggregate& aggregate,
                                   const std::string& configuration_hash) {
  std::string text = "configuration=" + configuration_hash + "\nsetup=" + aggregate.setup +
                     "\nsource=" + aggregate.source + "\ncontext=" +
                     aggregate.context.Key(schema) + "\nn=" + std::to_string(aggregate.stats.n) +
                     "\nfailures=" + std::to_string(aggregate.stats.failures) + "\n";
  for (std::size_t i = 0; i < aggregate.stats.features.size(); ++i) {
    const FeatureStats& f = aggregate.stats.features[i];
    if (f.count == 0 && f.cycle_count == 0) continue;
    text += schema.performance[i].name + "=" + std::to_string(f.count) + "," +
            FormatNumber(f.mean) + "," + FormatNumber(f.m2) + "," +
            std::to_string(f.cycle_count) + "," + FormatNumber(f.cycle_mean) + "\n";
  }
  return Sha256Hex(text);
}

Status ContributionWriter::Start(std::int64_t known_next_id) {
  // Experiences and aggregates share one id sequence: the fold order of their evaluations.
  if (known_next_id > 0) {
    next_id_ = known_next_id;
  } else {
    BBLIB_ASSIGN_OR_RETURN(Statement last, connection_->Prepare(kLastContributionId));
    BBLIB_ASSIGN_OR_RETURN(bool row, last.Step());
    next_id_ = (row ? last.Int(0) : 0) + 1;
  }
  BBLIB_ASSIGN_OR_RETURN(find_experience_, connection_->Handle(kFindExperience));
  BBLIB_ASSIGN_OR_RETURN(insert_experience_, connection_->Handle(kInsertExperience));
  return Status::Ok();
}

Result<std::int64_t> ContributionWriter::ContextId(const Context& context) {
  auto found = context_cache_->find(context.bins);
  if (found != context_cache_->end()) return found->second;
  bool created = false;
  BBLIB_ASSIGN_OR_RETURN(std::int64_t id,
                         FindOrCreateContext(connection_, *casebase_, context, &created));
  if (created) ++contexts_added_;
  context_cache_->emplace(context.bins, id);
  return id;
}

Result<ContributionWriter::Touched*> ContributionWriter::Evaluation(
    const ConfigRef& configuration, const Context& context, std::int64_t context_id,
    const std::string& setup) {
  EvaluationKey key{configuration.id, context_id, setup};
  auto found = index_.find(key);
  if (found != index_.end()) return &touched_[found->second];
  Touched touched;
  touched.key = key;
  touched.configuration = configuration;
  touched.context = context;
  touched.setup = setup;
  const PendingEvaluations::Entry* pending =
      pending_ != nullptr ? pending_->Find(casebase_->id, key) : nullptr;
  auto cached = evaluation_cache_ != nullptr ? evaluation_cache_->find(key)
                                             : EvaluationCache::iterator();
  if (pending != nullptr) {
    // Changed by an earlier operation of this batch; its rows still hold `stored`.
    touched.id = pending->id;
    touched.stats = pending->stats;
    touched.stored = pending->stored;
  } else if (evaluation_cache_ != nullptr && cached != evaluation_cache_->end()) {
    touched.id = cached->second.first;
    touched.stats = cached->second.second;
  } else {
    BBLIB_ASSIGN_OR_RETURN(auto existing, LoadEvaluation(connection_, *casebase_, key));
    if (existing) {
      touched.id = existing->first;
      touched.stats = std::move(existing->second);
    } else {
      BBLIB_ASSIGN_OR_RETURN(touched.id, InsertEvaluation(connection_, key));
      touched.stats.features.resize(casebase_->schema.performance.size());
      ++evaluations_added_;
    }
  }
  if (pending == nullptr) touched.stored = touched.stats;
  // Features appended since the stats were sized have no values yet.
  touched.stats.features.resize(casebase_->schema.performance.size());
  index_.emplace(std::move(key), touched_.size());
  touched_.push_back(std::move(touched));
  return &touched_.back();
}

Result<bool> ContributionWriter::AddExperience(const Experience& e, const std::string& origin,
                                               std::int64_t committed_at_ms,
                                               const ConfigRef& configuration,
                                               const std::string& digest, std::size_t index) {
  // The insert itself finds a known key (ON CONFLICT ... DO NOTHING): the digest is looked up
  // only then, so a new experience costs one probe of the key index instead of two.
  Context context = Context::Discretize(casebase_->schema, e.state);
  BBLIB_ASSIGN_OR_RETURN(std::int64_t context_id, ContextId(context));
  std::size_t touched_before = touched_.size();
  std::int64_t evaluations_before = evaluations_added_;
  BBLIB_ASSIGN_OR_RETURN(Touched * touched,
                         Evaluation(configuration, context, context_id, e.setup));
  std::int64_t id = next_id_;
  {
    Statement stmt(connection_, insert_experience_);
    stmt.Bind(1, id).Bind(2, casebase_->id).BindRef(3, origin).BindRef(4, e.experience_id);
    stmt.BindRef(5, digest).Bind(6, configuration.id).BindRef(7, e.setup).BindRef(8, e.source);
    stmt.Bind(9, std::string_view(OutcomeName(e.outcome))).Bind(10, committed_at_ms);
    // The values in the row itself (experience_values.h), encoded into reused buffers.
    EncodeStateValues(e.state, &state_blob_);
    EncodePerformanceValues(e.performance, &performance_blob_);
    stmt.Bind(11, touched->id).BindBlobRef(12, state_blob_).BindBlobRef(13, performance_blob_);
    BBLIB_RETURN_IF_ERROR(stmt.Run());
  }
  if (sqlite3_changes64(connection_->get()) == 0) {
    Statement stmt(connection_, find_experience_);
    stmt.Bind(1, casebase_->id).BindRef(2, origin).BindRef(3, e.experience_id);
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) {
      return Internal("experience_id '" + e.experience_id + "' was neither inserted nor found");
    }
    if (stmt.Text(0) != digest) {
      return Status(StatusCode::kConflict,
                    "experience_id '" + e.experience_id + "' (index " + std::to_string(index) +
                        ") is already stored with other content",
                    {{"index", std::to_string(index)}, {"field", "/experience_id"}});
    }
    // A duplicate: the evaluation it touched only for this insert is not touched after all
    // (its evaluation existed already, as the stored copy's; the check keeps that exact).
    if (touched_.size() > touched_before) {
      if (evaluations_added_ > evaluations_before) {
        BBLIB_RETURN_IF_ERROR(DeleteEvaluation(connection_, touched->id));
        --evaluations_added_;
      }
      index_.erase(touched->key);
      touched_.pop_back();
    }
    return false;
  }
  ++next_id_;
  AddExperienceValues(e.outcome == Outcome::kFailure, e.performance, &touched->stats);
  return true;
}

Result<bool> ContributionWriter::AddAggregate(const Aggregate& a, const ConfigRef& configuration,
                                              std::size_t index) {
  Context context = a.context;
  context.bins.resize(casebase_->schema.state.size(), Context::kMissing);
  Aggregate padded = a;
  padded.context = context;
  padded.stats.features.resize(casebase_->schema.performance.size());
  std::string content = AggregateContentDigest(casebase_->schema, padded, configuration.hash);
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt, connection_->Prepare("SELECT content FROM aggregates WHERE "
                                             "casebase_id = ? AND digest = ?"));
    stmt.Bind(1, casebase_->id).Bind(2, a.digest);
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (row) {
      if (stmt.Text(0) == content) return false;
      return Status(StatusCode::kConflict,
                    "aggregate " + a.digest.substr(0, 12) + " (index " + std::to_string(index) +
                        ") is already stored with other content",
                    {{"index", std::to_string(index)}});
    }
  }
  BBLIB_ASSIGN_OR_RETURN(std::int64_t context_id, ContextId(context));
  BBLIB_ASSIGN_OR_RETURN(Touched * touched, Evaluation(configuration, context, context_id, a.setup));
  std::int64_t id = next_id_++;
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection_->Prepare("INSERT INTO aggregates (id, casebase_id, digest, content, "
                             "configuration_id, setup, source, context_id, n, failures, "
                             "committed_at_ms, evaluation_id) "
                             "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"));
    stmt.Bind(1, id).Bind(2, casebase_->id).Bind(3, a.digest).Bind(4, content);
    stmt.Bind(5, configuration.id).Bind(6, a.setup).Bind(7, a.source).Bind(8, context_id);
    stmt.Bind(9, a.stats.n).Bind(10, a.stats.failures).Bind(11, a.committed_at_ms);
    stmt.Bind(12, touched->id);
    BBLIB_RETURN_IF_ERROR(stmt.Run());
  }
  for (std::size_t i = 0; i < padded.stats.features.size(); ++i) {
    const FeatureStats& f = padded.stats.features[i];
    if (f.count == 0 && f.cycle_count == 0) continue;
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection_->Prepare("INSERT INTO aggregate_stats (aggregate_id, feature_id, count, "
                             "mean, m2, cycle_count, cycle_mean) VALUES (?, ?, ?, ?, ?, ?, ?)"));
    stmt.Bind(1, id).Bind(2, casebase_->performance_ids[i]).Bind(3, f.count).Bind(4, f.mean);
    stmt.Bind(5, f.m2).Bind(6, f.cycle_count).Bind(7, f.cycle_mean);
    BBLIB_RETURN_IF_ERROR(stmt.Run());
  }
  touched->stats = EvaluationStats::Merge(touched->stats, padded.stats);
  return true;
}

Result<std::vector<EvaluationRecord>> ContributionWriter::Finish() {
  std::vector<EvaluationRecord> out;
  out.reserve(touched_.size());
  if (pending_ != nullptr) {
    for (Touched& t : touched_) {
      out.push_back({t.configuration.name, t.configuration.hash, t.context, t.setup, t.stats});
      pending_->Put(*casebase_, t.key, {t.id, std::move(t.stats), std::move(t.stored)});
    }
    touched_.clear();
    index_.clear();
    return out;
  }
  for (const Touched& t : touched_) {
    BBLIB_RETURN_IF_ERROR(SaveEvaluation(connection_, *casebase_, t.id, t.stats, &t.stored));
    out.push_back({t.configuration.name, t.configuration.hash, t.context, t.setup, t.stats});
  }
  if (evaluation_cache_ != nullptr) {
    // Bounded: a writer touching many evaluations starts over rather than growing without end.
    if (evaluation_cache_->size() + touched_.size() > kMaxCachedEvaluations) {
      evaluation_cache_->clear();
    }
    for (const Touched& t : touched_) {
      if (touched_.size() > kMaxCachedEvaluations) break;
      (*evaluation_cache_)[t.key] = {t.id, t.stats};
    }
  }
  return out;
}

}  // namespace bblib
