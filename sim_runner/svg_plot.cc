#include "sim_runner/svg_plot.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "core/canonical.h"

namespace bblib::sim {
namespace {

constexpr const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                    "#17becf", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};
constexpr int kPaletteSize = 10;

std::string F(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

std::string Escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

}  // namespace

std::string PlanViewSvg(const Course& course, const RunResult& run, const std::string& title) {
  const double scale = 60;  // px per m
  const double w = (course.max_x - course.min_x) * scale, h = (course.max_y - course.min_y) * scale;
  auto px = [&](double x) { return F((x - course.min_x) * scale); };
  auto py = [&](double y) { return F((course.max_y - y) * scale); };
  const double legend = 18.0 * static_cast<double>(std::min<std::size_t>(run.configurations.size(), 12)) + 40;
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + F(w) + "\" height=\"" +
                  F(h + legend) + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"#fafafa\"/>\n";
  // Course elements: footprints shaded by their top height (darker is higher).
  for (const TerrainBox& b : course.boxes) {
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(b.pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(b.roll, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const double top = b.centre.z() + 0.5 * std::abs(r(2, 2)) * b.size.z();
    const int grey = static_cast<int>(std::clamp(225 - top * 300, 90.0, 225.0));
    std::string points;
    for (auto [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
      const Eigen::Vector3d c = b.centre + r * Eigen::Vector3d(sx * b.size.x() / 2,
                                                               sy * b.size.y() / 2, 0);
      points += px(c.x()) + "," + py(c.y()) + " ";
    }
    s += "<polygon points=\"" + points + "\" fill=\"rgb(" + std::to_string(grey) + "," +
         std::to_string(grey) + "," + std::to_string(grey) + ")\" stroke=\"#888\" " +
         "stroke-width=\"0.5\"/>\n";
  }
  // The path, dashed.
  std::string path;
  for (const auto& p : course.path) path += px(p.x()) + "," + py(p.y()) + " ";
  s += "<polyline points=\"" + path +
       "\" fill=\"none\" stroke=\"#333\" stroke-width=\"1.5\" stroke-dasharray=\"6,4\"/>\n";
  // The track, one polyline per run of constant configuration.
  for (std::size_t i = 0; i < run.track.size();) {
    std::size_t j = i;
    std::string pts;
    while (j < run.track.size() && run.track[j].configuration == run.track[i].configuration) {
      pts += px(run.track[j].x) + "," + py(run.track[j].y) + " ";
      ++j;
    }
    if (j < run.track.size()) pts += px(run.track[j].x) + "," + py(run.track[j].y);
    s += "<polyline points=\"" + pts + "\" fill=\"none\" stroke=\"" +
         kPalette[run.track[i].configuration % kPaletteSize] + "\" stroke-width=\"3\"/>\n";
    i = j;
  }
  if (run.has_failure_point) {
    const std::string x = px(run.failure_point.x()), y = py(run.failure_point.y());
    s += "<circle cx=\"" + x + "\" cy=\"" + y +
         "\" r=\"9\" fill=\"none\" stroke=\"red\" stroke-width=\"3\"/>\n";
    s += "<text x=\"" + x + "\" y=\"" + y + "\" dx=\"12\" fill=\"red\">" +
         Escape(run.summary.failure) + "</text>\n";
  }
  // Title and legend below the map.
  double y = h + 16;
  s += "<text x=\"8\" y=\"" + F(y) + "\" font-weight=\"bold\">" + Escape(title) + "</text>\n";
  for (std::size_t i = 0; i < run.configurations.size() && i < 12; ++i) {
    y += 18;
    s += "<rect x=\"8\" y=\"" + F(y - 10) + "\" width=\"20\" height=\"6\" fill=\"" +
         kPalette[i % kPaletteSize] + "\"/><text x=\"34\" y=\"" + F(y - 4) + "\">" +
         Escape(run.configurations[i]) + "</text>\n";
  }
  return s + "</svg>\n";
}

std::string FeaturePlotSvg(const RunResult& run, const std::string& title) {
  struct Panel {
    const char* label;
    bool state;
    int index;
  };
  const Panel panels[] = {{"step_hazard (m)", true, kStepHazard},
                          {"slope_x (deg)", true, kSlopeX},
                          {"roughness", true, kRoughness},
                          {"velocity_x (mm/s)", false, kVelocityX},
                          {"power (W)", false, kPower},
                          {"ssm (mm)", false, kSsm},
                          {"dsa (deg)", false, kDsa}};
  const double width = 760, panel_h = 90, left = 120, right = 20, top = 30;
  const double height = top + panel_h * std::size(panels) + 30;
  double max_d = 0.1;
  for (const auto& c : run.cycles) max_d = std::max(max_d, c.progress);
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + F(width) +
                  "\" height=\"" + F(height) + "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"8\" y=\"18\" " +
       std::string("font-weight=\"bold\">") + Escape(title) + "</text>\n";
  for (std::size_t k = 0; k < std::size(panels); ++k) {
    const Panel& p = panels[k];
    const double y0 = top + panel_h * static_cast<double>(k), y1 = y0 + panel_h - 15;
    double lo = 0, hi = 1e-9;
    for (const auto& c : run.cycles) {
      const double v = p.state ? c.result.state[p.index] : c.result.mean[p.index];
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
    if (hi - lo < 1e-9) hi = lo + 1;
    auto X = [&](double d) { return F(left + (width - left - right) * d / max_d); };
    auto Y = [&](double v) { return F(y1 - (y1 - y0) * (v - lo) / (hi - lo)); };
    s += "<rect x=\"" + F(left) + "\" y=\"" + F(y0) + "\" width=\"" + F(width - left - right) +
         "\" height=\"" + F(y1 - y0) + "\" fill=\"none\" stroke=\"#ccc\"/>\n";
    s += "<text x=\"8\" y=\"" + F((y0 + y1) / 2) + "\">" + p.label + "</text>\n";
    s += "<text x=\"" + F(left - 4) + "\" y=\"" + F(y0 + 10) + "\" text-anchor=\"end\">" +
         FormatNumber(std::round(hi * 100) / 100) + "</text><text x=\"" + F(left - 4) +
         "\" y=\"" + F(y1) + "\" text-anchor=\"end\">" + FormatNumber(std::round(lo * 100) / 100) +
         "</text>\n";
    // One dot per cycle, coloured by its configuration; red for a failure.
    for (const auto& c : run.cycles) {
      const double v = p.state ? c.result.state[p.index] : c.result.mean[p.index];
      const auto it = std::find(run.configurations.begin(), run.configurations.end(),
                                c.configuration);
      const auto ci = static_cast<int>(it - run.configurations.begin());
      s += "<circle cx=\"" + X(c.progress) + "\" cy=\"" + Y(v) + "\" r=\"2.5\" fill=\"" +
           (c.failure ? "red" : kPalette[ci % kPaletteSize]) + "\"/>\n";
    }
  }
  s += "<text x=\"" + F(left) + "\" y=\"" + F(height - 8) + "\">distance along the path: 0 .. " +
       FormatNumber(std::round(max_d * 10) / 10) + " m</text>\n";
  return s + "</svg>\n";
}

Status WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) return Status(StatusCode::kUnavailable, "cannot write " + path);
  return Status::Ok();
}

}  // namespace bblib::sim
