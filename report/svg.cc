#include "report/svg.h"

#include <cmath>
#include <cstdio>

namespace bblib::report {

std::string XmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out.push_back(c);
    }
  }
  return out;
}

std::string Num(double value, int digits) {
  if (std::abs(value) < 1e-12) return "0";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*g", digits, value);
  return buffer;
}

std::vector<double> NiceTicks(double lo, double hi, int count) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) {
    ticks.push_back(lo);
    return ticks;
  }
  double raw = (hi - lo) / std::max(1, count);
  double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double factor : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = factor * magnitude;
    if (step >= raw) break;
  }
  double first = std::ceil(lo / step - 1e-9) * step;
  for (double t = first; t <= hi + step * 1e-9; t += step) {
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
    if (ticks.size() > 50) break;
  }
  return ticks;
}

Svg::Svg(double width, double height, const std::string& title) : width_(width), height_(height) {
  body_ += "<title>" + XmlEscape(title) + "</title>\n";
  Rect(0, 0, width, height, "#ffffff");
}

void Svg::Rect(double x, double y, double w, double h, const std::string& fill,
               const std::string& extra) {
  body_ += "<rect x=\"" + Num(x, 6) + "\" y=\"" + Num(y, 6) + "\" width=\"" + Num(w, 6) +
           "\" height=\"" + Num(h, 6) + "\" fill=\"" + fill + "\"" +
           (extra.empty() ? "" : " " + extra) + "/>\n";
}

void Svg::Line(double x1, double y1, double x2, double y2, const std::string& stroke,
               double width, const std::string& extra) {
  body_ += "<line x1=\"" + Num(x1, 6) + "\" y1=\"" + Num(y1, 6) + "\" x2=\"" + Num(x2, 6) +
           "\" y2=\"" + Num(y2, 6) + "\" stroke=\"" + stroke + "\" stroke-width=\"" +
           Num(width) + "\"" + (extra.empty() ? "" : " " + extra) + "/>\n";
}

void Svg::Circle(double cx, double cy, double r, const std::string& fill,
                 const std::string& extra) {
  body_ += "<circle cx=\"" + Num(cx, 6) + "\" cy=\"" + Num(cy, 6) + "\" r=\"" + Num(r) +
           "\" fill=\"" + fill + "\"" + (extra.empty() ? "" : " " + extra) + "/>\n";
}

void Svg::Polyline(const std::vector<std::pair<double, double>>& points,
                   const std::string& stroke, double width) {
  std::string list;
  for (const auto& [x, y] : points) list += Num(x, 6) + "," + Num(y, 6) + " ";
  body_ += "<polyline points=\"" + list + "\" fill=\"none\" stroke=\"" + stroke +
           "\" stroke-width=\"" + Num(width) + "\"/>\n";
}

void Svg::Text(double x, double y, const std::string& text, double size, const std::string& anchor,
               double rotate, const std::string& extra) {
  body_ += "<text x=\"" + Num(x, 6) + "\" y=\"" + Num(y, 6) + "\" font-size=\"" + Num(size) +
           "\" text-anchor=\"" + anchor + "\"";
  if (rotate != 0) {
    body_ += " transform=\"rotate(" + Num(rotate) + " " + Num(x, 6) + " " + Num(y, 6) + ")\"";
  }
  body_ += (extra.empty() ? "" : " " + extra) + ">" + XmlEscape(text) + "</text>\n";
}

void Svg::Raw(const std::string& element) { body_ += element + "\n"; }

std::string Svg::Finish() const {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + Num(width_, 6) + "\" height=\"" +
         Num(height_, 6) + "\" viewBox=\"0 0 " + Num(width_, 6) + " " + Num(height_, 6) +
         "\" font-family=\"Helvetica, Arial, sans-serif\">\n" + body_ + "</svg>\n";
}

}  // namespace bblib::report
