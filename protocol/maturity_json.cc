#include "protocol/maturity_json.h"

#include <nlohmann/json.hpp>

namespace bblib {

std::string EncodeMaturityJson(const Schema& schema, const Counts& counts,
                               const Maturity& maturity) {
  using nlohmann::ordered_json;
  ordered_json out;
  out["casebase"] = schema.name;
  out["counts"] = {{"behaviors", counts.behaviors},       {"configurations", counts.configurations},
                   {"contexts", counts.contexts},         {"evaluations", counts.evaluations},
                   {"experiences", counts.experiences},   {"aggregates", counts.aggregates},
                   {"failures", counts.failures}};
  ordered_json histograms = ordered_json::array();
  for (const auto& h : maturity.histograms) {
    histograms.push_back({{"feature", h.feature},
                          {"unit", h.unit},
                          {"centers", h.centers},
                          {"experiences", h.experiences},
                          {"evaluations", h.evaluations},
                          {"lacking", h.lacking}});
  }
  out["histograms"] = std::move(histograms);
  ordered_json boxplots = ordered_json::array();
  for (const auto& b : maturity.boxplots) {
    ordered_json box = {{"feature", b.feature},
                        {"unit", b.unit},
                        {"kind", PerformanceKindName(b.kind)},
                        {"count", b.count}};
    if (b.count > 0) {
      box["min"] = b.min;
      box["q1"] = b.q1;
      box["median"] = b.median;
      box["q3"] = b.q3;
      box["max"] = b.max;
      box["whisker_low"] = b.whisker_low;
      box["whisker_high"] = b.whisker_high;
      box["outliers"] = b.outliers;
    }
    boxplots.push_back(std::move(box));
  }
  out["boxplots"] = std::move(boxplots);
  ordered_json features = ordered_json::array();
  for (const auto& c : maturity.coverage.features) {
    features.push_back({{"feature", c.feature}, {"visited", c.visited}, {"bins", c.bins}});
  }
  out["coverage"] = {{"features", std::move(features)},
                     {"visited_contexts", maturity.coverage.visited_contexts},
                     {"joint_bins", maturity.coverage.joint_bins},
                     {"joint", maturity.coverage.joint_ratio()}};
  return out.dump(2);
}

}  // namespace bblib
