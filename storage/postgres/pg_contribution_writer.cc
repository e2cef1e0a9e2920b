#include "storage/postgres/pg_contribution_writer.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "storage/postgres/pg_evaluations.h"

namespace bblib::pg {

std::int64_t ContributionWriter::ContextId(const Context& context) {
  auto found = context_cache_->find(context.bins);
  if (found != context_cache_->end()) return found->second;
  bool created = false;
  std::int64_t id = FindOrCreateContext(tx_, *casebase_, context, &created);
  if (created) ++contexts_added_;
  context_cache_->emplace(context.bins, id);
  return id;
}

ContributionWriter::Touched* ContributionWriter::Evaluation(const ConfigRef& configuration,
                                                            const Context& context,
                                                            std::int64_t context_id,
                                                            const std::string& setup) {
  EvaluationKey key{configuration.id, context_id, setup};
  auto found = index_.find(key);
  if (found != index_.end()) return &touched_[found->second];
  Touched touched;
  touched.configuration = configuration;
  touched.context = context;
  touched.setup = setup;
  auto existing = LoadEvaluation(tx_, *casebase_, key);
  if (existing) {
    touched.id = existing->first;
    touched.stats = std::move(existing->second);
  } else {
    touched.id = InsertEvaluation(tx_, key);
    touched.stats.features.resize(casebase_->schema.performance.size());
    ++evaluations_added_;
  }
  index_.emplace(key, touched_.size());
  touched_.push_back(std::move(touched));
  return &touched_.back();
}

void ContributionWriter::Prefetch(const std::vector<std::pair<std::string, std::string>>& keys) {
  std::vector<std::string> origins, ids;
  for (const auto& [origin, id] : keys) {
    origins.push_back(origin);
    ids.push_back(id);
  }
  for (const auto& row : tx_.exec_params(
           "SELECT e.origin, e.experience_id, e.digest FROM unnest($2::text[], $3::text[]) AS "
           "k(o, i) JOIN experiences e ON e.casebase_id = $1 AND e.origin = k.o AND "
           "e.experience_id = k.i",
           casebase_->id, TextArray(origins), TextArray(ids))) {
    known_[{Text(row[0]), Text(row[1])}] = Text(row[2]);
  }
  prefetched_ = true;
}

Result<bool> ContributionWriter::CheckExperience(const std::string& origin,
                                                 const std::string& experience_id,
                                                 const std::string& digest, std::size_t index) {
  std::pair<std::string, std::string> key(origin, experience_id);
  std::optional<std::string> stored;
  if (prefetched_) {
    auto found = known_.find(key);
    if (found != known_.end()) stored = found->second;
  } else {
    FlushExperiences();  // the lookup must see the held rows
    pqxx::result known = tx_.exec_params(
        "SELECT digest FROM experiences WHERE casebase_id = $1 AND origin = $2 AND "
        "experience_id = $3",
        casebase_->id, origin, experience_id);
    if (!known.empty()) stored = Text(known[0][0]);
  }
  if (stored) {
    if (*stored == digest) return false;
    return Status(StatusCode::kConflict,
                  "experience_id '" + experience_id + "' (index " + std::to_string(index) +
                      ") is already stored with other content",
                  {{"index", std::to_string(index)}, {"field", "/experience_id"}});
  }
  if (prefetched_) known_.emplace(std::move(key), digest);
  return true;
}

Result<bool> ContributionWriter::AddExperience(const Experience& e, const std::string& origin,
                                               std::int64_t committed_at_ms,
                                               const ConfigRef& configuration,
                                               const std::string& digest, std::size_t index) {
  BBLIB_ASSIGN_OR_RETURN(bool fresh, CheckExperience(origin, e.experience_id, digest, index));
  if (!fresh) return false;
  AppendExperience(e, origin, committed_at_ms, configuration, digest);
  return true;
}

void ContributionWriter::AppendExperience(const Experience& e, const std::string& origin,
                                          std::int64_t committed_at_ms,
                                          const ConfigRef& configuration,
                                          const std::string& digest) {
  Context context = Context::Discretize(casebase_->schema, e.state);
  std::int64_t context_id = ContextId(context);
  Touched* touched = Evaluation(configuration, context, context_id, e.setup);
  Pending row;
  row.origin = origin;
  row.experience_id = e.experience_id;
  row.digest = digest;
  row.setup = e.setup;
  row.source = e.source;
  row.outcome = OutcomeName(e.outcome);
  row.configuration_id = configuration.id;
  row.committed_at_ms = committed_at_ms;
  row.evaluation_id = touched->id;
  for (std::size_t i = 0; i < e.state.size(); ++i) {
    if (std::isnan(e.state[i])) continue;
    row.state_ids.push_back(casebase_->state_ids[i]);
    row.state_values.push_back(e.state[i]);
  }
  std::vector<std::pair<double, double>> values(e.performance.size());
  for (std::size_t i = 0; i < e.performance.size(); ++i) {
    values[i] = {e.performance[i].mean, e.performance[i].std};
    if (std::isnan(e.performance[i].mean)) continue;
    row.performance_ids.push_back(casebase_->performance_ids[i]);
    row.means.push_back(e.performance[i].mean);
    row.stds.push_back(e.performance[i].std);  // NaN: NULL
  }
  pending_.push_back(std::move(row));
  AddExperienceValues(e.outcome == Outcome::kFailure, values, &touched->stats);
}

void ContributionWriter::FlushExperiences() {
  if (pending_.empty()) return;
  // Ids in call order: writers are serialized (the writer row), so nobody else draws from the
  // sequence meanwhile, and the values drawn by one statement ascend.
  std::vector<std::int64_t> ids;
  for (const auto& row : tx_.exec_params(
           "SELECT nextval('contribution_ids') FROM generate_series(1, $1)",
           static_cast<std::int64_t>(pending_.size()))) {
    ids.push_back(Int(row[0]));
  }
  std::sort(ids.begin(), ids.end());
  std::vector<std::string> origins, experience_ids, digests, setups, sources, outcomes;
  std::vector<std::int64_t> configurations, committed, evaluations;
  std::vector<std::int64_t> state_rows, state_features, performance_rows, performance_features;
  std::vector<double> state_values, means, stds;
  for (std::size_t i = 0; i < pending_.size(); ++i) {
    Pending& p = pending_[i];
    origins.push_back(std::move(p.origin));
    experience_ids.push_back(std::move(p.experience_id));
    digests.push_back(std::move(p.digest));
    setups.push_back(std::move(p.setup));
    sources.push_back(std::move(p.source));
    outcomes.push_back(std::move(p.outcome));
    configurations.push_back(p.configuration_id);
    committed.push_back(p.committed_at_ms);
    evaluations.push_back(p.evaluation_id);
    for (std::size_t k = 0; k < p.state_ids.size(); ++k) {
      state_rows.push_back(ids[i]);
      state_features.push_back(p.state_ids[k]);
      state_values.push_back(p.state_values[k]);
    }
    for (std::size_t k = 0; k < p.performance_ids.size(); ++k) {
      performance_rows.push_back(ids[i]);
      performance_features.push_back(p.performance_ids[k]);
      means.push_back(p.means[k]);
      stds.push_back(p.stds[k]);
    }
  }
  pending_.clear();
  tx_.exec_params(
      "INSERT INTO experiences (id, casebase_id, origin, experience_id, digest, "
      "configuration_id, setup, source, outcome, committed_at_ms, evaluation_id) SELECT u.id, "
      "$1, u.o, u.x, u.d, u.c, u.s, u.src, u.r, u.t, u.e FROM unnest($2::bigint[], $3::text[], "
      "$4::text[], $5::text[], $6::bigint[], $7::text[], $8::text[], $9::text[], $10::bigint[], "
      "$11::bigint[]) AS u(id, o, x, d, c, s, src, r, t, e)",
      casebase_->id, IntArray(ids), TextArray(origins), TextArray(experience_ids),
      TextArray(digests), IntArray(configurations), TextArray(setups), TextArray(sources),
      TextArray(outcomes), IntArray(committed), IntArray(evaluations));
  if (!state_rows.empty()) {
    tx_.exec_params(
        "INSERT INTO experience_state (experience_id, feature_id, value) SELECT * FROM "
        "unnest($1::bigint[], $2::bigint[], $3::float8[])",
        IntArray(state_rows), IntArray(state_features), DoubleArray(state_values));
  }
  if (!performance_rows.empty()) {
    tx_.exec_params(
        "INSERT INTO experience_performance (experience_id, feature_id, mean, std) SELECT * "
        "FROM unnest($1::bigint[], $2::bigint[], $3::float8[], $4::float8[])",
        IntArray(performance_rows), IntArray(performance_features), DoubleArray(means),
        DoubleArray(stds));
  }
}

Result<bool> ContributionWriter::AddAggregate(const Aggregate& a, const ConfigRef& configuration,
                                              std::size_t index) {
  FlushExperiences();  // ids in call order
  Context context = a.context;
  context.bins.resize(casebase_->schema.state.size(), Context::kMissing);
  Aggregate padded = a;
  padded.context = context;
  padded.stats.features.resize(casebase_->schema.performance.size());
  std::string content = AggregateContentDigest(casebase_->schema, padded, configuration.hash);
  pqxx::result known =
      tx_.exec_params("SELECT content FROM aggregates WHERE casebase_id = $1 AND digest = $2",
                      casebase_->id, a.digest);
  if (!known.empty()) {
    if (Text(known[0][0]) == content) return false;
    return Status(StatusCode::kConflict,
                  "aggregate " + a.digest.substr(0, 12) + " (index " + std::to_string(index) +
                      ") is already stored with other content",
                  {{"index", std::to_string(index)}});
  }
  std::int64_t context_id = ContextId(context);
  Touched* touched = Evaluation(configuration, context, context_id, a.setup);
  std::int64_t id = Int(tx_.exec_params1(
      "INSERT INTO aggregates (casebase_id, digest, content, configuration_id, setup, source, "
      "context_id, n, failures, committed_at_ms, evaluation_id) VALUES ($1, $2, $3, $4, $5, $6, "
      "$7, $8, $9, $10, $11) RETURNING id",
      casebase_->id, a.digest, content, configuration.id, a.setup, a.source, context_id,
      a.stats.n, a.stats.failures, a.committed_at_ms, touched->id)[0]);
  for (std::size_t i = 0; i < padded.stats.features.size(); ++i) {
    const FeatureStats& f = padded.stats.features[i];
    if (f.count == 0 && f.cycle_count == 0) continue;
    tx_.exec_params(
        "INSERT INTO aggregate_stats (aggregate_id, feature_id, count, mean, m2, cycle_count, "
        "cycle_mean) VALUES ($1, $2, $3, $4, $5, $6, $7)",
        id, casebase_->performance_ids[i], f.count, Num(f.mean), Num(f.m2), f.cycle_count,
        Num(f.cycle_mean));
  }
  touched->stats = EvaluationStats::Merge(touched->stats, padded.stats);
  return true;
}

std::vector<EvaluationRecord> ContributionWriter::Finish() {
  FlushExperiences();
  std::vector<std::pair<std::int64_t, const EvaluationStats*>> rows;
  std::vector<EvaluationRecord> out;
  out.reserve(touched_.size());
  for (const Touched& t : touched_) {
    rows.emplace_back(t.id, &t.stats);
    out.push_back({t.configuration.name, t.configuration.hash, t.context, t.setup, t.stats});
  }
  SaveEvaluations(tx_, *casebase_, rows);
  return out;
}

}  // namespace bblib::pg
