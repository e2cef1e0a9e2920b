#include "report/plots.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "report/svg.h"

namespace bblib::report {
namespace {

constexpr const char* kBar = "#4a7ab5";
constexpr const char* kAxis = "#333333";
constexpr const char* kGrid = "#e3e3e3";

// A y axis from 0 (or lo) to hi mapped onto [top, bottom] pixels, with ticks and grid lines.
struct Axis {
  double lo, hi, top, bottom;
  double Y(double v) const { return bottom - (v - lo) / (hi - lo) * (bottom - top); }
};

void DrawYAxis(Svg& svg, const Axis& axis, double left, double right, const std::string& label) {
  for (double t : NiceTicks(axis.lo, axis.hi, 5)) {
    double y = axis.Y(t);
    svg.Line(left, y, right, y, kGrid, 1);
    svg.Text(left - 6, y + 4, Num(t), 10, "end");
  }
  svg.Line(left, axis.top, left, axis.bottom, kAxis, 1);
  svg.Text(14, (axis.top + axis.bottom) / 2, label, 11, "middle", -90);
}

}  // namespace

std::string HistogramSvg(const BinHistogram& h, const std::string& casebase) {
  const double width = 640, height = 360, left = 64, right = 620, top = 44, bottom = 300;
  Svg svg(width, height, casebase + ": contributions per bin of " + h.feature);
  svg.Text(width / 2, 24, casebase + " — " + h.feature + " (contributions per bin)", 14,
           "middle", 0, "font-weight=\"bold\"");
  std::int64_t peak = 1;
  for (auto c : h.experiences) peak = std::max(peak, c);
  Axis axis{0, static_cast<double>(peak), top, bottom};
  DrawYAxis(svg, axis, left, right, "contributions (step cycles)");
  std::size_t bins = h.centers.size();
  double slot = (right - left) / static_cast<double>(std::max<std::size_t>(1, bins));
  for (std::size_t b = 0; b < bins; ++b) {
    double x = left + slot * static_cast<double>(b);
    auto count = static_cast<double>(h.experiences[b]);
    if (count > 0) {
      svg.Rect(x + slot * 0.1, axis.Y(count), slot * 0.8, bottom - axis.Y(count), kBar,
               "class=\"bar\" data-bin=\"" + std::to_string(b) + "\" data-count=\"" +
                   std::to_string(h.experiences[b]) + "\"");
    }
    // Label every bin when few, otherwise about ten of them.
    std::size_t every = std::max<std::size_t>(1, bins / 10);
    if (b % every == 0 || b + 1 == bins) {
      svg.Text(x + slot / 2, bottom + 16, Num(h.centers[b], 3), 10, "middle");
    }
  }
  svg.Line(left, bottom, right, bottom, kAxis, 1);
  svg.Text((left + right) / 2, bottom + 40, h.feature + " [" + h.unit + "] (bin centers)", 11,
           "middle");
  return svg.Finish();
}

std::string BoxPlotsSvg(const Schema& schema, const std::vector<BoxPlot>& boxes,
                        PerformanceKind kind) {
  std::vector<const BoxPlot*> chosen;
  for (const auto& b : boxes) {
    if (b.kind == kind) chosen.push_back(&b);
  }
  const double panel = 120, top = 50, bottom = 300, height = 350;
  double width = std::max(300.0, panel * static_cast<double>(chosen.size()) + 20);
  std::string kind_name = PerformanceKindName(kind);
  Svg svg(width, height, schema.name + ": " + kind_name + " features (evaluation means)");
  svg.Text(width / 2, 24, schema.name + " — " + kind_name + " features (box plots of evaluation means)",
           14, "middle", 0, "font-weight=\"bold\"");
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const BoxPlot& b = *chosen[i];
    int index = schema.FindPerformance(b.feature);
    double lo = index >= 0 ? schema.performance[static_cast<std::size_t>(index)].min : b.min;
    double hi = index >= 0 ? schema.performance[static_cast<std::size_t>(index)].max : b.max;
    double left = 10 + panel * static_cast<double>(i) + 50;
    double center = left + 30;
    Axis axis{lo, hi, top, bottom};
    for (double t : NiceTicks(lo, hi, 4)) {
      svg.Line(left, axis.Y(t), left + 55, axis.Y(t), kGrid, 1);
      svg.Text(left - 4, axis.Y(t) + 4, Num(t), 9, "end");
    }
    svg.Line(left, top, left, bottom, kAxis, 1);
    svg.Text(center, bottom + 18, b.feature, 11, "middle");
    svg.Text(center, bottom + 32, "[" + b.unit + "]  n=" + std::to_string(b.count), 9, "middle");
    if (b.count == 0) {
      svg.Text(center, (top + bottom) / 2, "no data", 10, "middle");
      continue;
    }
    std::string data = "class=\"box\" data-feature=\"" + XmlEscape(b.feature) + "\" data-median=\"" +
                       Num(b.median, 8) + "\"";
    svg.Line(center, axis.Y(b.whisker_low), center, axis.Y(b.q1), kAxis, 1);
    svg.Line(center, axis.Y(b.q3), center, axis.Y(b.whisker_high), kAxis, 1);
    svg.Line(center - 8, axis.Y(b.whisker_low), center + 8, axis.Y(b.whisker_low), kAxis, 1);
    svg.Line(center - 8, axis.Y(b.whisker_high), center + 8, axis.Y(b.whisker_high), kAxis, 1);
    double box_top = axis.Y(b.q3);
    svg.Rect(center - 16, box_top, 32, std::max(1.0, axis.Y(b.q1) - box_top), "#cfe0f3",
             data + " stroke=\"" + std::string(kBar) + "\"");
    svg.Line(center - 16, axis.Y(b.median), center + 16, axis.Y(b.median), "#b5443a", 2);
    for (double o : b.outliers) {
      svg.Circle(center, axis.Y(std::clamp(o, lo, hi)), 2.5, "none",
                 "stroke=\"#b5443a\" class=\"outlier\"");
    }
  }
  return svg.Finish();
}

std::string CoverageHeatmapSvg(const Schema& schema, const std::vector<EvaluationRecord>& evals,
                               std::size_t fx, std::size_t fy) {
  const StateFeature& x = schema.state[fx];
  const StateFeature& y = schema.state[fy];
  int nx = x.MaxBin() + 1, ny = y.MaxBin() + 1;
  std::map<std::pair<int, int>, std::int64_t> counts;
  std::int64_t peak = 1;
  for (const auto& e : evals) {
    if (!e.context.Has(fx) || !e.context.Has(fy)) continue;
    auto& c = counts[{e.context.bins[fx], e.context.bins[fy]}];
    c += e.stats.n;
    peak = std::max(peak, c);
  }
  const double left = 70, top = 50, cell = std::clamp(480.0 / std::max(nx, ny), 6.0, 28.0);
  double width = left + cell * nx + 120, height = top + cell * ny + 70;
  Svg svg(width, height, schema.name + ": coverage of " + x.name + " x " + y.name);
  svg.Text(width / 2, 24, schema.name + " — visited contexts: " + x.name + " × " + y.name, 14,
           "middle", 0, "font-weight=\"bold\"");
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      double px = left + cell * i, py = top + cell * (ny - 1 - j);
      auto it = counts.find({i, j});
      if (it == counts.end()) {
        svg.Rect(px, py, cell - 1, cell - 1, "#f2f2f2");
        continue;
      }
      // Log shading so that a few heavily visited bins do not hide the rest.
      double level = std::log1p(static_cast<double>(it->second)) / std::log1p(static_cast<double>(peak));
      int shade = static_cast<int>(220 - 170 * level);
      std::string fill = "rgb(" + std::to_string(shade / 2) + "," + std::to_string(shade) + ",230)";
      svg.Rect(px, py, cell - 1, cell - 1, fill,
               "class=\"cell\" data-count=\"" + std::to_string(it->second) + "\"");
    }
  }
  std::size_t every_x = std::max(1, nx / 8), every_y = std::max(1, ny / 8);
  for (int i = 0; i < nx; i += static_cast<int>(every_x)) {
    svg.Text(left + cell * (i + 0.5), top + cell * ny + 14, Num(x.BinCenter(i), 3), 9, "middle");
  }
  for (int j = 0; j < ny; j += static_cast<int>(every_y)) {
    svg.Text(left - 6, top + cell * (ny - 1 - j + 0.5) + 3, Num(y.BinCenter(j), 3), 9, "end");
  }
  svg.Text(left + cell * nx / 2, top + cell * ny + 40, x.name + " [" + x.unit + "]", 11, "middle");
  svg.Text(16, top + cell * ny / 2, y.name + " [" + y.unit + "]", 11, "middle", -90);
  svg.Text(left + cell * nx + 10, top + 10, "darker: more", 9);
  svg.Text(left + cell * nx + 10, top + 24, "contributions", 9);
  svg.Text(left + cell * nx + 10, top + 38, "grey: unvisited", 9);
  return svg.Finish();
}

std::string GrowthSvg(const std::vector<GrowthPoint>& growth, const std::string& casebase) {
  const double width = 640, height = 360, left = 64, right = 600, top = 44, bottom = 300;
  Svg svg(width, height, casebase + ": growth of the library");
  svg.Text(width / 2, 24, casebase + " — growth: contexts and evaluations against contributions",
           14, "middle", 0, "font-weight=\"bold\"");
  double max_x = growth.empty() ? 1 : static_cast<double>(growth.back().contributions);
  double max_y = 1;
  for (const auto& p : growth) {
    max_y = std::max(max_y, static_cast<double>(std::max(p.contexts, p.evaluations)));
  }
  Axis axis{0, max_y, top, bottom};
  DrawYAxis(svg, axis, left, right, "distinct count");
  auto X = [&](double v) { return left + v / std::max(1.0, max_x) * (right - left); };
  for (double t : NiceTicks(0, std::max(1.0, max_x), 6)) {
    svg.Text(X(t), bottom + 16, Num(t), 10, "middle");
  }
  svg.Line(left, bottom, right, bottom, kAxis, 1);
  std::vector<std::pair<double, double>> contexts = {{X(0), axis.Y(0)}};
  std::vector<std::pair<double, double>> evaluations = {{X(0), axis.Y(0)}};
  for (const auto& p : growth) {
    contexts.emplace_back(X(static_cast<double>(p.contributions)),
                          axis.Y(static_cast<double>(p.contexts)));
    evaluations.emplace_back(X(static_cast<double>(p.contributions)),
                             axis.Y(static_cast<double>(p.evaluations)));
  }
  svg.Polyline(evaluations, "#b5443a");
  svg.Polyline(contexts, kBar);
  svg.Text((left + right) / 2, bottom + 40, "contributions recorded (experiences and imports)", 11,
           "middle");
  svg.Line(right - 150, top + 10, right - 130, top + 10, "#b5443a", 2);
  svg.Text(right - 125, top + 14, "evaluations", 10);
  svg.Line(right - 150, top + 26, right - 130, top + 26, kBar, 2);
  svg.Text(right - 125, top + 30, "contexts", 10);
  return svg.Finish();
}

}  // namespace bblib::report
