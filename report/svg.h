// A small SVG writer for bblib's plots: shapes, text (escaped), groups, and "nice" axis ticks.
// Output is deterministic (fixed number formatting). Not thread-safe per object.
#pragma once

#include <string>
#include <vector>

namespace bblib::report {

class Svg {
 public:
  Svg(double width, double height, const std::string& title);

  void Rect(double x, double y, double w, double h, const std::string& fill,
            const std::string& extra = "");
  void Line(double x1, double y1, double x2, double y2, const std::string& stroke,
            double width = 1, const std::string& extra = "");
  void Circle(double cx, double cy, double r, const std::string& fill,
              const std::string& extra = "");
  void Polyline(const std::vector<std::pair<double, double>>& points, const std::string& stroke,
                double width = 1.5);
  // anchor: start, middle, end; rotate in degrees about (x, y).
  void Text(double x, double y, const std::string& text, double size = 11,
            const std::string& anchor = "start", double rotate = 0,
            const std::string& extra = "");
  void Raw(const std::string& element);

  std::string Finish() const;

 private:
  double width_;
  double height_;
  std::string body_;
};

// Escapes &, <, >, " for XML text and attributes.
std::string XmlEscape(const std::string& text);
// A number with at most `digits` significant digits, no exponent for ordinary magnitudes.
std::string Num(double value, int digits = 4);
// Tick values covering [lo, hi] at a 1-2-5 step, about `count` of them.
std::vector<double> NiceTicks(double lo, double hi, int count = 5);

}  // namespace bblib::report
