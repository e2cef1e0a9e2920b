#include "query/snapshot.h"

#include <cmath>
#include <limits>

#include "query/prepared_query.h"
#include "query/snapshot_updater.h"

namespace bblib::query {

Result<std::shared_ptr<const Snapshot>> Snapshot::Build(
    const Schema& schema, const std::vector<ConfigurationSpec>& configurations,
    const std::vector<Behavior>& behaviors, const std::vector<EvaluationRecord>& evaluations) {
  BBLIB_RETURN_IF_ERROR(schema.Validate());
  Snapshot empty;
  empty.schema_ = std::make_shared<const Schema>(schema);

  // Normalized bin centers per state feature: clamp((center - min) / (max - min), 0, 1).
  auto normalized = std::make_shared<std::vector<std::vector<double>>>();
  auto normalized_f = std::make_shared<std::vector<std::vector<float>>>();
  for (const StateFeature& feature : schema.state) {
    std::vector<double> values;
    std::vector<float> values_f;
    for (int bin = 0; bin <= feature.MaxBin(); ++bin) {
      values.push_back(feature.Normalize(feature.BinCenter(bin)));
      values_f.push_back(static_cast<float>(values.back()));
    }
    normalized->push_back(std::move(values));
    normalized_f->push_back(std::move(values_f));
  }
  empty.normalized_ = std::move(normalized);
  empty.normalized_f_ = std::move(normalized_f);
  empty.behaviors_ = std::make_shared<const BehaviorIndex>();
  empty.config_ids_ = std::make_shared<const std::unordered_map<std::string, std::uint32_t>>();
  empty.setups_ = std::make_shared<const std::vector<std::string>>();
  return empty.Apply(evaluations, configurations, behaviors);
}

Result<std::shared_ptr<const Snapshot>> Snapshot::Apply(
    const std::vector<EvaluationRecord>& evaluations,
    const std::vector<ConfigurationSpec>& configurations,
    const std::vector<Behavior>& behaviors) const {
  Updater updater(*this);
  BBLIB_RETURN_IF_ERROR(updater.AddBehaviors(behaviors));
  BBLIB_RETURN_IF_ERROR(updater.AddConfigurations(configurations));
  BBLIB_RETURN_IF_ERROR(updater.AddEvaluations(evaluations));
  return updater.Finish();
}

std::size_t Snapshot::SharedBlocks(const Snapshot& other) const {
  std::size_t shared = 0;
  for (std::size_t b = 0; b < blocks_.size() && b < other.blocks_.size(); ++b) {
    if (blocks_[b] == other.blocks_[b]) ++shared;
  }
  return shared;
}

double Snapshot::TaskUpperBound(std::uint32_t id, const PreparedQuery& query) const {
  // SPEC section 4 eq. 4 with each mean replaced by the nearest point of the box, the missing
  // error where some evaluation lacks the feature (whichever is smaller): at least the
  // Sim^Task_e of every evaluation the box contains.
  const std::size_t count = schema_->performance.size();
  const std::size_t base = std::size_t{id} * 3 * count;
  bool any = false;
  for (std::size_t j = 0; j < count && !any; ++j) {
    any = task_boxes_[base + j] <= task_boxes_[base + count + j] ||
          task_boxes_[base + 2 * count + j] != 0.0f;
  }
  if (!any) return -std::numeric_limits<double>::infinity();  // no evaluation at all
  if (query.task_features.empty()) return 1.0;
  double sum = 0;
  for (std::size_t a = 0; a < query.task_features.size(); ++a) {
    const std::size_t j = query.task_features[a];
    const double lo = task_boxes_[base + j], hi = task_boxes_[base + count + j];
    const double target = query.task_targets[a];
    double error = std::numeric_limits<double>::infinity();
    if (lo <= hi) {
      const double d = target < lo ? lo - target : target > hi ? target - hi : 0.0;
      error = d * d;
    }
    if (task_boxes_[base + 2 * count + j] != 0.0f) error = std::min(error, query.missing_error);
    sum += query.task_weights[a] * error;
  }
  return 1.0 - sum / query.task_weight_sum;
}

}  // namespace bblib::query
