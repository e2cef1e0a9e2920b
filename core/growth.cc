#include "core/growth.h"

#include <algorithm>
#include <set>
#include <string>
#include <tuple>

namespace bblib {

std::vector<GrowthPoint> ComputeGrowth(const CaseBaseContent& content, std::size_t max_points) {
  struct Item {
    std::int64_t at;
    int kind;  // 0 experience, 1 aggregate
    std::string key;
    std::vector<int> context;
    std::string evaluation;
    std::int64_t n;
  };
  std::vector<Item> items;
  for (const auto& e : content.experiences) {
    Context c = Context::Discretize(content.schema, e.state);
    items.push_back({e.committed_at_ms, 0, e.origin + "/" + e.experience_id, c.bins,
                     e.configuration + "|" + e.setup, 1});
  }
  for (const auto& a : content.aggregates) {
    items.push_back({a.committed_at_ms, 1, a.digest, a.context.bins,
                     a.configuration + "|" + a.setup, a.stats.n});
  }
  std::sort(items.begin(), items.end(), [](const Item& x, const Item& y) {
    return std::tie(x.at, x.kind, x.key) < std::tie(y.at, y.kind, y.key);
  });
  std::vector<GrowthPoint> all;
  std::set<std::vector<int>> contexts;
  std::set<std::pair<std::string, std::vector<int>>> evaluations;
  GrowthPoint point;
  for (const auto& item : items) {
    contexts.insert(item.context);
    evaluations.insert({item.evaluation, item.context});
    point.committed_at_ms = item.at;
    point.contributions += 1;
    point.experiences += item.n;
    point.contexts = static_cast<std::int64_t>(contexts.size());
    point.evaluations = static_cast<std::int64_t>(evaluations.size());
    all.push_back(point);
  }
  if (all.size() <= max_points || max_points < 2) return all;
  std::vector<GrowthPoint> sampled;
  for (std::size_t i = 0; i < max_points; ++i) {
    sampled.push_back(all[i * (all.size() - 1) / (max_points - 1)]);
  }
  return sampled;
}

}  // namespace bblib
