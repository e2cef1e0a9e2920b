#include "protocol/maturity_json.h"

#include <nlohmann/json.hpp>

namespace bblib {
namespace {

using nlohmann::ordered_json;

ordered_json CountsJson(const Counts& counts) {
  return {{"behaviors", counts.behaviors},     {"configurations", counts.configurations},
          {"contexts", counts.contexts},       {"evaluations", counts.evaluations},
          {"experiences", counts.experiences}, {"aggregates", counts.aggregates},
          {"failures", counts.failures}};
}

ordered_json MaturityJson(const Schema& schema, const Counts& counts, const Maturity& maturity) {
  ordered_json out;
  out["casebase"] = schema.name;
  out["counts"] = CountsJson(counts);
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
  return out;
}

ordered_json GroupsJson(const std::vector<GroupCounts>& groups) {
  ordered_json out = ordered_json::array();
  for (const auto& g : groups) {
    out.push_back({{"name", g.name},
                   {"experiences", g.experiences},
                   {"aggregates", g.aggregates},
                   {"contributions", g.contributions},
                   {"failures", g.failures},
                   {"evaluations", g.evaluations},
                   {"contexts", g.contexts}});
  }
  return out;
}

ordered_json ReportJson(const StatsReport& r) {
  ordered_json out = MaturityJson(r.schema, r.counts, r.maturity);
  const MaturitySummary& s = r.summary;
  out["filter"] = {{"setup", r.filter.setup}, {"source", r.filter.source}};
  out["selection"] = CountsJson(r.selection);
  out["per_setup"] = GroupsJson(s.setups);
  out["per_source"] = GroupsJson(s.sources);
  ordered_json confidence = ordered_json::array();
  for (const auto& f : s.confidence.features) {
    confidence.push_back({{"feature", f.feature},
                          {"unit", f.unit},
                          {"count", f.count},
                          {"mean_se", f.mean_se},
                          {"median_se", f.median_se},
                          {"max_se", f.max_se}});
  }
  out["confidence"] = {{"min_n", s.confidence.min_n},
                       {"evaluations", s.confidence.evaluations},
                       {"low_n", s.confidence.low_n},
                       {"features", std::move(confidence)}};
  out["sim_only"] = {{"contexts", s.sim.contexts},
                     {"sim_only", s.sim.sim_only},
                     {"with_real", s.sim.with_real},
                     {"share", s.sim.share()}};
  ordered_json gaps = ordered_json::array();
  for (const auto& g : s.gaps) {
    gaps.push_back({{"direction", g.direction},
                    {"feature", g.feature},
                    {"known", g.known},
                    {"in_range", g.in_range},
                    {"threshold", g.threshold},
                    {"configurations", g.configurations},
                    {"examples", g.examples},
                    {"extreme", g.has_extreme ? ordered_json(g.extreme) : ordered_json()},
                    {"gap", g.gap()}});
  }
  out["gaps"] = std::move(gaps);
  ordered_json top = ordered_json::array();
  for (const auto& c : s.top_contexts) {
    ordered_json values = ordered_json::object();
    for (std::size_t i = 0; i < c.bins.size() && i < r.schema.state.size(); ++i) {
      if (c.bins[i] >= 0) values[r.schema.state[i].name] = r.schema.state[i].BinCenter(c.bins[i]);
    }
    top.push_back({{"context", c.key},
                   {"values", std::move(values)},
                   {"contributions", c.contributions},
                   {"evaluations", c.evaluations},
                   {"configurations", c.configurations},
                   {"real", c.real}});
  }
  out["top_contexts"] = std::move(top);
  ordered_json growth = ordered_json::array();
  for (const auto& p : r.growth) {
    growth.push_back({{"committed_at_ms", p.committed_at_ms},
                      {"contributions", p.contributions},
                      {"experiences", p.experiences},
                      {"contexts", p.contexts},
                      {"evaluations", p.evaluations}});
  }
  out["growth"] = std::move(growth);
  return out;
}

}  // namespace

std::string EncodeMaturityJson(const Schema& schema, const Counts& counts,
                               const Maturity& maturity) {
  return MaturityJson(schema, counts, maturity).dump(2);
}

std::string EncodeStatsReportJson(const StatsReport& report) { return ReportJson(report).dump(2); }

std::string EncodeStatsComparisonJson(const std::string& left_label, const StatsReport& left,
                                      const std::string& right_label, const StatsReport& right) {
  ordered_json out;
  out["left"] = {{"label", left_label}, {"stats", ReportJson(left)}};
  out["right"] = {{"label", right_label}, {"stats", ReportJson(right)}};
  return out.dump(2);
}

}  // namespace bblib
