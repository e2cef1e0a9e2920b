// ContributionWriter::Preload: the contexts and evaluations a call touches, found or created
// in a few statements.
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "storage/postgres/pg_contribution_writer.h"

namespace bblib::pg {

void ContributionWriter::Preload(const std::vector<Key>& keys) {
  // Contexts: the known ones in one query, the new ones in two statements.
  std::map<std::string, const Context*> wanted;  // Context::Key -> context
  for (const Key& key : keys) {
    if (context_cache_->count(key.context.bins) == 0) {
      wanted.emplace(key.context.Key(casebase_->schema), &key.context);
    }
  }
  if (!wanted.empty()) {
    std::vector<std::string> names;
    for (const auto& [name, context] : wanted) names.push_back(name);
    for (const auto& row : tx_.exec_params(
             "SELECT id, key FROM contexts WHERE casebase_id = $1 AND key = ANY($2::text[])",
             casebase_->id, TextArray(names))) {
      auto found = wanted.find(Text(row[1]));
      if (found == wanted.end()) continue;
      context_cache_->emplace(found->second->bins, Int(row[0]));
      wanted.erase(found);
    }
  }
  if (!wanted.empty()) {
    std::vector<std::string> names;
    for (const auto& [name, context] : wanted) names.push_back(name);
    std::vector<std::int64_t> bin_contexts, bin_features, bins;
    for (const auto& row : tx_.exec_params(
             "INSERT INTO contexts (casebase_id, key) SELECT $1, unnest($2::text[]) RETURNING "
             "id, key",
             casebase_->id, TextArray(names))) {
      const Context* context = wanted.at(Text(row[1]));
      std::int64_t id = Int(row[0]);
      context_cache_->emplace(context->bins, id);
      ++contexts_added_;
      for (std::size_t i = 0; i < context->bins.size() && i < casebase_->state_ids.size(); ++i) {
        if (context->bins[i] < 0) continue;
        bin_contexts.push_back(id);
        bin_features.push_back(casebase_->state_ids[i]);
        bins.push_back(context->bins[i]);
      }
    }
    if (!bin_contexts.empty()) {
      tx_.exec_params(
          "INSERT INTO context_bins (context_id, feature_id, bin) SELECT * FROM "
          "unnest($1::bigint[], $2::bigint[], $3::int[])",
          IntArray(bin_contexts), IntArray(bin_features), IntArray(bins));
    }
  }
  // Evaluations: the known ones with their feature rows in two queries, the new ones in one.
  std::vector<const Key*> order;
  std::map<EvaluationKey, std::size_t> position;  // key -> index in order
  for (const Key& key : keys) {
    EvaluationKey k{key.configuration.id, context_cache_->at(key.context.bins), key.setup};
    if (index_.count(k) != 0 || position.count(k) != 0) continue;
    position.emplace(k, order.size());
    order.push_back(&key);
  }
  if (order.empty()) return;
  std::vector<std::int64_t> configurations, contexts;
  std::vector<std::string> setups;
  for (const auto& [k, i] : position) {
    configurations.push_back(k.configuration_id);
    contexts.push_back(k.context_id);
    setups.push_back(k.setup);
  }
  std::vector<std::optional<std::pair<std::int64_t, EvaluationStats>>> found(order.size());
  std::map<std::int64_t, std::size_t> by_id;
  for (const auto& row : tx_.exec_params(
           "SELECT v.id, v.configuration_id, v.context_id, v.setup, v.n, v.failures FROM "
           "unnest($1::bigint[], $2::bigint[], $3::text[]) AS k(c, x, s) JOIN evaluations v ON "
           "v.configuration_id = k.c AND v.context_id = k.x AND v.setup = k.s",
           IntArray(configurations), IntArray(contexts), TextArray(setups))) {
    std::size_t i = position.at({Int(row[1]), Int(row[2]), Text(row[3])});
    EvaluationStats stats;
    stats.n = Int(row[4]);
    stats.failures = Int(row[5]);
    stats.features.resize(casebase_->schema.performance.size());
    found[i] = std::make_pair(Int(row[0]), std::move(stats));
    by_id[Int(row[0])] = i;
  }
  if (!by_id.empty()) {
    std::vector<std::int64_t> ids;
    for (const auto& [id, i] : by_id) ids.push_back(id);
    for (const auto& row : tx_.exec_params(
             "SELECT evaluation_id, feature_id, count, mean, m2, cycle_count, cycle_mean FROM "
             "evaluation_stats WHERE evaluation_id = ANY($1::bigint[])",
             IntArray(ids))) {
      int feature = casebase_->PerformanceIndex(Int(row[1]));
      if (feature < 0) continue;
      found[by_id.at(Int(row[0]))]->second.features[static_cast<std::size_t>(feature)] = {
          Int(row[2]), Double(row[3]), Double(row[4]), Int(row[5]), Double(row[6])};
    }
  }
  configurations.clear();
  contexts.clear();
  setups.clear();
  for (const auto& [k, i] : position) {
    if (found[i]) continue;
    configurations.push_back(k.configuration_id);
    contexts.push_back(k.context_id);
    setups.push_back(k.setup);
  }
  if (!configurations.empty()) {
    for (const auto& row : tx_.exec_params(
             "INSERT INTO evaluations (configuration_id, context_id, setup, n, failures) SELECT "
             "c, x, s, 0, 0 FROM unnest($1::bigint[], $2::bigint[], $3::text[]) AS k(c, x, s) "
             "RETURNING id, configuration_id, context_id, setup",
             IntArray(configurations), IntArray(contexts), TextArray(setups))) {
      std::size_t i = position.at({Int(row[1]), Int(row[2]), Text(row[3])});
      EvaluationStats stats;
      stats.features.resize(casebase_->schema.performance.size());
      found[i] = std::make_pair(Int(row[0]), std::move(stats));
      ++evaluations_added_;
    }
  }
  // Touched in the order of the keys, as Evaluation() would have made them.
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Key& key = *order[i];
    Touched touched;
    touched.id = found[i]->first;
    touched.configuration = key.configuration;
    touched.context = key.context;
    touched.setup = key.setup;
    touched.stats = std::move(found[i]->second);
    index_.emplace(EvaluationKey{key.configuration.id, context_cache_->at(key.context.bins),
                                 key.setup},
                   touched_.size());
    touched_.push_back(std::move(touched));
  }
}

}  // namespace bblib::pg
