#include "sim_runner/course.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

namespace bblib::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kBury = 0.05;      // boxes reach this far below the ground plane
constexpr double kSlabDepth = 0.3;  // thickness of tilted slabs (ramps, slopes)

// A parse error carrying its position; thrown only inside this file, caught in ParseCourse.
struct CourseError {
  std::string message;
  int line;
  std::string field;
};

[[noreturn]] void Fail(const YAML::Node& node, const std::string& message,
                       const std::string& field) {
  throw CourseError{message, node.Mark().line + 1, field};
}

double Number(const YAML::Node& map, const char* key, double fallback, bool required,
              const std::string& where) {
  const YAML::Node v = map[key];
  if (!v) {
    if (required) Fail(map, std::string("missing '") + key + "'", where + "/" + key);
    return fallback;
  }
  double x = 0;
  if (!v.IsScalar() || !YAML::convert<double>::decode(v, x) || !std::isfinite(x))
    Fail(v, std::string("'") + key + "' must be a finite number", where + "/" + key);
  return x;
}

Eigen::Vector2d Point(const YAML::Node& v, const std::string& where) {
  if (!v.IsSequence() || v.size() != 2) Fail(v, "expected a point [x, y]", where);
  double x = 0, y = 0;
  if (!YAML::convert<double>::decode(v[0], x) || !YAML::convert<double>::decode(v[1], y) ||
      !std::isfinite(x) || !std::isfinite(y))
    Fail(v, "point coordinates must be finite numbers", where);
  return {x, y};
}

// Element frame: origin `at`, x axis along `heading`.
struct Frame {
  Eigen::Vector2d origin;
  double heading;
  Eigen::Vector2d Apply(double x, double y) const {
    const double c = std::cos(heading), s = std::sin(heading);
    return origin + Eigen::Vector2d(c * x - s * y, s * x + c * y);
  }
};

// An upright box covering [x0, x0 + length] x [-width/2, width/2] of the frame up to `top`.
TerrainBox Upright(const Frame& f, double x0, double length, double y0, double width, double top,
                   const std::string& element) {
  TerrainBox b;
  const Eigen::Vector2d c = f.Apply(x0 + length / 2, y0);
  b.centre = {c.x(), c.y(), (top - kBury) / 2};
  b.size = {length, width, top + kBury};
  b.yaw = f.heading;
  b.element = element;
  return b;
}

// A tilted slab whose top is the plane z = base + tan(ax) x + tan(ay) y over the rectangle
// [x0, x0 + length] x [-width/2, width/2] (R = Rz(heading) Ry(-ax) Rx(ay)).
TerrainBox Slab(const Frame& f, double x0, double length, double width, double base, double ax,
                double ay, const std::string& element) {
  TerrainBox b;
  b.yaw = f.heading;
  b.pitch = -ax;
  b.roll = ay;
  // The slab's top normal in the element frame: R_y(-ax) R_x(ay) e_z.
  const Eigen::Vector3d n(-std::sin(ax) * std::cos(ay), -std::sin(ay),
                          std::cos(ax) * std::cos(ay));
  const Eigen::Vector3d top_centre(x0 + length / 2, 0, base + std::tan(ax) * length / 2);
  const Eigen::Vector3d c_local = top_centre - n * (kSlabDepth / 2);
  const Eigen::Vector2d c = f.Apply(c_local.x(), c_local.y());
  b.centre = {c.x(), c.y(), c_local.z()};
  b.size = {length / std::cos(ax), width / std::cos(ay), kSlabDepth};
  b.element = element;
  return b;
}

void AddElement(const YAML::Node& e, const std::string& where, Course* course) {
  if (!e.IsMap()) Fail(e, "an element must be a map", where);
  if (!e["type"] || !e["type"].IsScalar()) Fail(e, "missing 'type'", where + "/type");
  const std::string type = e["type"].as<std::string>();
  if (!e["at"]) Fail(e, "missing 'at'", where + "/at");
  const Frame f{Point(e["at"], where + "/at"), Number(e, "heading", 0, false, where) * kDeg};
  const double width = Number(e, "width", 3.0, false, where);
  const double base = Number(e, "base", 0, false, where);
  auto& boxes = course->boxes;
  if (type == "step" || type == "box" || type == "wall") {
    const double height = Number(e, "height", type == "wall" ? 0.6 : 0, type != "wall", where);
    const double length = Number(e, "length", 0, true, where);
    boxes.push_back(Upright(f, 0, length, 0, width, base + height, type));
  } else if (type == "ramp" || type == "slope") {
    const double length = Number(e, "length", 0, true, where);
    double ax = Number(e, "angle_x", 0, false, where) * kDeg;
    if (type == "ramp") ax = std::atan2(Number(e, "rise", 0, true, where), length);
    const double ay = Number(e, "angle_y", 0, false, where) * kDeg;
    boxes.push_back(Slab(f, 0, length, width, base, ax, ay, type));
  } else if (type == "stairs") {
    const int count = static_cast<int>(Number(e, "count", 0, true, where));
    const double rise = Number(e, "rise", 0, true, where);
    const double run = Number(e, "run", 0.35, false, where);
    const double top = Number(e, "top_length", 1.0, false, where);
    const bool down = e["down"] && e["down"].as<bool>(false);
    if (count < 1 || count > 50) Fail(e, "'count' must be 1..50", where + "/count");
    const double total = count * run + top + (down ? count * run : 0);
    for (int k = 0; k < count; ++k) {
      const double x0 = k * run;
      const double len = down ? total - 2 * x0 : total - x0;
      boxes.push_back(Upright(f, x0, len, 0, width, base + (k + 1) * rise, type));
    }
  } else if (type == "hill") {
    const double up = Number(e, "up", 0, true, where), top = Number(e, "top", 0, true, where);
    const double dn = Number(e, "down", 0, true, where);
    const double h = Number(e, "height", 0, true, where);
    boxes.push_back(Slab(f, 0, up, width, base, std::atan2(h, up), 0, type));
    boxes.push_back(Upright(f, up, top, 0, width, base + h, type));
    boxes.push_back(Slab(f, up + top, dn, width, base + h, std::atan2(-h, dn), 0, type));
  } else if (type == "obstacle_field") {
    const double length = Number(e, "length", 0, true, where);
    const double density = Number(e, "density", 0, true, where);
    const double hmin = Number(e, "min_height", 0.02, false, where);
    const double hmax = Number(e, "max_height", 0, true, where);
    const double smin = Number(e, "min_size", 0.1, false, where);
    const double smax = Number(e, "max_size", 0.3, false, where);
    const auto seed = static_cast<std::uint64_t>(Number(e, "seed", 1, false, where));
    if (density < 0 || density > 50) Fail(e, "'density' must be 0..50 per m^2", where + "/density");
    // Deterministic field: positions, sizes, heights and yaw from one seeded generator.
    std::mt19937_64 rng(seed);
    auto uniform = [&rng](double lo, double hi) {
      return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
    };
    const int n = static_cast<int>(std::lround(density * length * width));
    for (int i = 0; i < n; ++i) {
      const double x = uniform(0, length), y = uniform(-width / 2, width / 2);
      const double sx = uniform(smin, smax), sy = uniform(smin, smax);
      const double h = uniform(hmin, hmax), yaw = uniform(0, std::numbers::pi);
      TerrainBox b = Upright(Frame{f.Apply(x, y), f.heading + yaw}, -sx / 2, sx, 0, sy, base + h,
                             type);
      boxes.push_back(b);
    }
  } else {
    Fail(e["type"], "unknown element type '" + type + "'", where + "/type");
  }
}

Course ParseNode(const YAML::Node& root) {
  Course c;
  if (!root.IsMap()) Fail(root, "a course must be a map", "");
  if (root["name"]) c.name = root["name"].as<std::string>();
  if (root["description"]) c.description = root["description"].as<std::string>();
  c.friction = Number(root, "friction", 0.8, false, "");
  if (c.friction <= 0 || c.friction > 5) Fail(root, "'friction' must be in (0, 5]", "/friction");
  if (const YAML::Node b = root["bounds"]) {
    const Eigen::Vector2d x = Point(b["x"], "/bounds/x"), y = Point(b["y"], "/bounds/y");
    c.min_x = x[0], c.max_x = x[1], c.min_y = y[0], c.max_y = y[1];
    if (c.min_x >= c.max_x || c.min_y >= c.max_y) Fail(b, "empty bounds", "/bounds");
  }
  const YAML::Node path = root["path"];
  if (!path || !path.IsSequence() || path.size() < 2) Fail(root, "'path' needs 2+ points", "/path");
  for (std::size_t i = 0; i < path.size(); ++i)
    c.path.push_back(Point(path[i], "/path/" + std::to_string(i)));
  if (const YAML::Node elements = root["elements"]) {
    if (!elements.IsSequence()) Fail(elements, "'elements' must be a list", "/elements");
    for (std::size_t i = 0; i < elements.size(); ++i)
      AddElement(elements[i], "/elements/" + std::to_string(i), &c);
  }
  return c;
}

}  // namespace

double Course::StartYaw() const {
  const Eigen::Vector2d d = path[1] - path[0];
  return std::atan2(d.y(), d.x());
}

double Course::PathLength() const {
  double length = 0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

Result<Course> ParseCourse(const std::string& text, const std::string& file) {
  try {
    return ParseNode(YAML::Load(text));
  } catch (const CourseError& e) {
    Status s = InvalidArgument(file + ":" + std::to_string(e.line) + ": " + e.message, e.field);
    return s.With("file", file).With("line", std::to_string(e.line));
  } catch (const YAML::Exception& e) {
    return InvalidArgument(file + ": " + e.what()).With("file", file).With(
        "line", std::to_string(e.mark.line + 1));
  }
}

Result<Course> LoadCourse(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound("cannot read course file " + path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParseCourse(buffer.str(), path);
}

}  // namespace bblib::sim
