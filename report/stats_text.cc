#include "report/stats_text.h"

#include <algorithm>
#include <cstdio>

namespace bblib::report {
namespace {

std::string Percent(std::int64_t part, double whole, int digits = 1) {
  return whole > 0 ? Fixed(100.0 * static_cast<double>(part) / whole, digits) + "%" : "-";
}

std::string Str(std::int64_t v) { return std::to_string(v); }

bool LooksNumeric(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || c == '.' || c == '-' || c == '%' || c == 'e' || c == '+')) {
      return false;
    }
  }
  return true;
}

std::string HistogramText(const BinHistogram& h) {
  std::size_t first = h.experiences.size(), last = 0;
  std::int64_t peak = 0;
  for (std::size_t b = 0; b < h.experiences.size(); ++b) {
    if (h.experiences[b] > 0) {
      first = std::min(first, b);
      last = std::max(last, b);
      peak = std::max(peak, h.experiences[b]);
    }
  }
  std::string out = h.feature + " [" + h.unit + "]";
  if (peak == 0) return out + ": no evaluations\n";
  out += ", bins " + Str(static_cast<std::int64_t>(first)) + ".." +
         Str(static_cast<std::int64_t>(last)) + " of 0.." +
         Str(static_cast<std::int64_t>(h.experiences.size()) - 1) +
         " (contributions, evaluations):\n";
  for (std::size_t b = first; b <= last; ++b) {
    // Bar length ceil(40 * count / peak), so that any count shows.
    auto width = static_cast<std::size_t>((40 * h.experiences[b] + peak - 1) / peak);
    char label[64];
    std::snprintf(label, sizeof(label), "  %9s  ", Short(h.centers[b]).c_str());
    out += label + std::string(width, '#') + std::string(40 - width, ' ') + " " +
           Str(h.experiences[b]) + ", " + Str(h.evaluations[b]) + "\n";
  }
  if (h.lacking > 0) out += "  (" + Str(h.lacking) + " evaluations lack it)\n";
  return out;
}

std::vector<std::string> CountRow(const std::string& label, const Counts& c) {
  return {label,
          Str(c.behaviors),
          Str(c.configurations),
          Str(c.contexts),
          Str(c.evaluations),
          Str(c.experiences),
          Str(c.aggregates),
          Str(c.failures)};
}

std::string GroupsText(const std::string& what, const std::vector<GroupCounts>& groups) {
  std::vector<std::vector<std::string>> rows = {
      {what, "experiences", "aggregates", "contributions", "failures", "evaluations", "contexts"}};
  for (const auto& g : groups) {
    rows.push_back({g.name, Str(g.experiences), Str(g.aggregates), Str(g.contributions),
                    Str(g.failures), Str(g.evaluations), Str(g.contexts)});
  }
  return TextTable(rows);
}

std::string BoxText(const std::vector<BoxPlot>& boxes, PerformanceKind kind) {
  std::vector<std::vector<std::string>> rows = {
      {"feature", "unit", "n", "min", "q1", "median", "q3", "max", "outliers"}};
  for (const auto& b : boxes) {
    if (b.kind != kind) continue;
    if (b.count == 0) {
      rows.push_back({b.feature, b.unit, "0"});
      continue;
    }
    rows.push_back({b.feature, b.unit, Str(b.count), Short(b.min), Short(b.q1), Short(b.median),
                    Short(b.q3), Short(b.max), Str(static_cast<std::int64_t>(b.outliers.size()))});
  }
  return TextTable(rows);
}

std::string GapStatus(const ActionGap& g) {
  if (!g.known) return "no such action feature";
  if (!g.in_range) return "outside the schema's range";
  return g.gap() ? "GAP" : "ok";
}

}  // namespace

std::string Short(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.4g", value);
  return buffer;
}

std::string Fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  return buffer;
}

std::string TextTable(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> widths;
  for (const auto& row : rows) {
    if (widths.size() < row.size()) widths.resize(row.size(), 0);
    for (std::size_t i = 0; i < row.size(); ++i) widths[i] = std::max(widths[i], row[i].size());
  }
  std::string out;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::string line;
    for (std::size_t i = 0; i < rows[r].size(); ++i) {
      const std::string& cell = rows[r][i];
      std::string pad(widths[i] - cell.size(), ' ');
      if (i > 0) line += "  ";
      line += (r > 0 && i > 0 && LooksNumeric(cell)) ? pad + cell : cell + pad;
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
    if (r == 0) {
      std::size_t total = 0;
      for (std::size_t i = 0; i < widths.size(); ++i) total += widths[i] + (i > 0 ? 2 : 0);
      out += std::string(total, '-') + "\n";
    }
  }
  return out;
}

std::string StatsReportText(const StatsReport& r, const std::string& title) {
  const MaturitySummary& s = r.summary;
  std::string out = title;
  if (!r.filter.setup.empty()) out += ", setup " + r.filter.setup;
  if (!r.filter.source.empty()) out += ", source " + r.filter.source;
  out += "\n\n";
  std::vector<std::vector<std::string>> counts = {
      {"", "behaviors", "configurations", "contexts", "evaluations", "experiences", "aggregates",
       "failures"},
      CountRow("case base", r.counts)};
  if (!r.filter.empty()) counts.push_back(CountRow("selection", r.selection));
  out += TextTable(counts);
  out += "\nPer setup:\n" + GroupsText("setup", s.setups);
  if (!s.sources.empty()) out += "\nPer source:\n" + GroupsText("source", s.sources);
  out += "\nState histograms (contributions per bin):\n";
  for (const auto& h : r.maturity.histograms) out += HistogramText(h);
  out += "\nAction features (box plots of the evaluation means):\n";
  out += BoxText(r.maturity.boxplots, PerformanceKind::kAction);
  out += "\nMeta features (box plots of the evaluation means):\n";
  out += BoxText(r.maturity.boxplots, PerformanceKind::kMeta);
  out += "\nCoverage of the context bins:\n";
  std::vector<std::vector<std::string>> cover = {{"feature", "visited", "bins", "share"}};
  for (const auto& c : r.maturity.coverage.features) {
    cover.push_back(
        {c.feature, Str(c.visited), Str(c.bins), Percent(c.visited, static_cast<double>(c.bins))});
  }
  cover.push_back(
      {"joint", Str(r.maturity.coverage.visited_contexts), Fixed(r.maturity.coverage.joint_bins, 0),
       Percent(r.maturity.coverage.visited_contexts, r.maturity.coverage.joint_bins, 3)});
  out += TextTable(cover);
  out += "\nConfidence: " + Str(s.confidence.low_n) + " of " + Str(s.confidence.evaluations) +
         " evaluations have n < " + Str(s.confidence.min_n) +
         "; standard error std/sqrt(n) of the evaluation means (n >= 2):\n";
  std::vector<std::vector<std::string>> se = {
      {"feature", "unit", "evaluations", "mean", "median", "max"}};
  for (const auto& f : s.confidence.features) {
    se.push_back(
        {f.feature, f.unit, Str(f.count), Short(f.mean_se), Short(f.median_se), Short(f.max_se)});
  }
  out += TextTable(se);
  out += "\nContexts known only from simulation: " + Str(s.sim.sim_only) + " of " +
         Str(s.sim.contexts) + " (" + Percent(s.sim.sim_only, static_cast<double>(s.sim.contexts)) +
         "); with a real evaluation: " + Str(s.sim.with_real) + "\n";
  out +=
      "\nAction gaps (a configuration moves that way when an evaluation's mean lies beyond the "
      "threshold):\n";
  std::vector<std::vector<std::string>> gaps = {{"direction", "feature", "threshold",
                                                 "configurations", "furthest mean", "status",
                                                 "examples"}};
  for (const auto& g : s.gaps) {
    std::string examples;
    for (const auto& e : g.examples) examples += (examples.empty() ? "" : ", ") + e;
    gaps.push_back({g.direction, g.feature, g.known ? Short(g.threshold) : "",
                    Str(g.configurations), g.has_extreme ? Short(g.extreme) : "", GapStatus(g),
                    examples});
  }
  out += TextTable(gaps);
  out += "\nMost visited contexts:\n";
  std::vector<std::vector<std::string>> top = {
      {"context", "contributions", "evaluations", "configurations", "real"}};
  for (const auto& c : s.top_contexts) {
    top.push_back({c.key, Str(c.contributions), Str(c.evaluations), Str(c.configurations),
                   c.real ? "yes" : "no"});
  }
  out += TextTable(top);
  if (!r.growth.empty()) {
    const GrowthPoint& last = r.growth.back();
    out += "\nGrowth: after " + Str(last.contributions) + " contributions (" +
           Str(last.experiences) + " step cycles), " + Str(last.contexts) + " contexts and " +
           Str(last.evaluations) + " evaluations\n";
  }
  return out;
}

std::string StatsComparisonText(const std::string& left_label, const StatsReport& a,
                                const std::string& right_label, const StatsReport& b) {
  std::vector<std::vector<std::string>> rows = {{"", left_label, right_label}};
  auto add = [&](const std::string& what, const std::string& x, const std::string& y) {
    rows.push_back({what, x, y});
  };
  const Counts& ca = a.filter.empty() ? a.counts : a.selection;
  const Counts& cb = b.filter.empty() ? b.counts : b.selection;
  add("configurations", Str(ca.configurations), Str(cb.configurations));
  add("contexts", Str(ca.contexts), Str(cb.contexts));
  add("evaluations", Str(ca.evaluations), Str(cb.evaluations));
  add("experiences", Str(ca.experiences), Str(cb.experiences));
  add("aggregates", Str(ca.aggregates), Str(cb.aggregates));
  add("failures", Str(ca.failures), Str(cb.failures));
  const auto& fa = a.maturity.coverage.features;
  const auto& fb = b.maturity.coverage.features;
  for (std::size_t i = 0; i < fa.size() && i < fb.size(); ++i) {
    add("coverage " + fa[i].feature, Str(fa[i].visited) + "/" + Str(fa[i].bins),
        Str(fb[i].visited) + "/" + Str(fb[i].bins));
  }
  add("coverage joint", Str(a.maturity.coverage.visited_contexts),
      Str(b.maturity.coverage.visited_contexts));
  add("sim-only contexts",
      Percent(a.summary.sim.sim_only, static_cast<double>(a.summary.sim.contexts)),
      Percent(b.summary.sim.sim_only, static_cast<double>(b.summary.sim.contexts)));
  add("evaluations n < " + Str(a.summary.confidence.min_n), Str(a.summary.confidence.low_n),
      Str(b.summary.confidence.low_n));
  const auto& ba = a.maturity.boxplots;
  const auto& bb = b.maturity.boxplots;
  for (std::size_t i = 0; i < ba.size() && i < bb.size(); ++i) {
    add("median " + ba[i].feature + " [" + ba[i].unit + "]",
        ba[i].count > 0 ? Short(ba[i].median) : "-", bb[i].count > 0 ? Short(bb[i].median) : "-");
  }
  for (std::size_t i = 0; i < a.summary.gaps.size() && i < b.summary.gaps.size(); ++i) {
    add("moves " + a.summary.gaps[i].direction, GapStatus(a.summary.gaps[i]),
        GapStatus(b.summary.gaps[i]));
  }
  return TextTable(rows);
}

}  // namespace bblib::report
