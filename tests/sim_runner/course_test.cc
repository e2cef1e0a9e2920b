// Course files: the shipped courses parse and build, element geometry is where the file says,
// and bad files are refused with the file, line and field.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim_runner/configuration_file.h"
#include "sim_runner/course.h"
#include "sim_runner/ode_handles.h"
#include "sim_runner/terrain.h"

namespace bblib::sim {
namespace {

Course Parse(const std::string& text) {
  Result<Course> c = ParseCourse(text, "test.yml");
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return c.ok() ? *c : Course{};
}

TEST(CourseTest, ShippedCoursesLoadAndTransferHasItsStepWithinTwoMetres) {
  OdeThreadScope ode;
  for (const std::string name : {"flat", "outdoor", "indoor", "transfer"}) {
    Result<std::string> path = ResolveDataFile(name, "courses");
    ASSERT_TRUE(path.ok()) << path.status().ToString();
    Result<Course> course = LoadCourse(*path);
    ASSERT_TRUE(course.ok()) << course.status().ToString();
    EXPECT_EQ(course->name, name);
    EXPECT_GT(course->PathLength(), 5);
  }
  Result<Course> transfer = LoadCourse(*ResolveDataFile("transfer", "courses"));
  ASSERT_TRUE(transfer.ok());
  Terrain terrain(*transfer);
  // The 12 cm step: ground before it, 12 cm after, within 2 m of the start.
  double riser = -1;
  for (double x = 0; x < 2.0; x += 0.01) {
    if (terrain.HeightAt(x, 0) > 0.119) {
      riser = x;
      break;
    }
  }
  EXPECT_GT(riser, 0.5);
  EXPECT_LT(riser, 2.0);
  EXPECT_NEAR(terrain.HeightAt(riser + 1.0, 0.0), 0.12, 1e-9);
  // Then the obstacle field: obstacles stand up to 20 cm above the plane.
  double highest = 0;
  for (double x = 3.5; x < 7.5; x += 0.02)
    for (double y = -1.2; y < 1.2; y += 0.02) highest = std::max(highest, terrain.HeightAt(x, y));
  EXPECT_GT(highest, 0.12 + 0.15);
  EXPECT_LE(highest, 0.12 + 0.20 + 1e-9);
}

TEST(CourseTest, RampSlopeStairsAndHillHaveTheirHeights) {
  OdeThreadScope ode;
  const Course c = Parse(R"(
name: t
path: [[0, 0], [10, 0]]
elements:
  - {type: ramp, at: [1, 0], length: 2, width: 2, rise: 0.2}
  - {type: stairs, at: [4, 0], count: 2, rise: 0.1, run: 0.5, top_length: 1, down: true}
  - {type: slope, at: [1, 5], length: 2, width: 2, angle_y: 10, base: 0.2}
  - {type: hill, at: [1, -5], up: 1, top: 1, down: 1, height: 0.3, width: 2}
  - {type: box, at: [8, 0], heading: 90, length: 1, width: 0.2, height: 0.05}
)");
  Terrain t(c);
  EXPECT_NEAR(t.HeightAt(2.0, 0.3), 0.1, 1e-6);    // ramp midway
  EXPECT_NEAR(t.HeightAt(4.25, 0), 0.1, 1e-9);     // first stair
  EXPECT_NEAR(t.HeightAt(4.75, 0), 0.2, 1e-9);     // second stair
  EXPECT_NEAR(t.HeightAt(5.5, 0), 0.2, 1e-9);      // landing
  EXPECT_NEAR(t.HeightAt(6.75, 0), 0.1, 1e-9);     // stairs down
  EXPECT_NEAR(t.HeightAt(7.2, 0), 0.0, 1e-9);
  EXPECT_NEAR(t.HeightAt(2.0, 5.5) - t.HeightAt(2.0, 4.5), std::tan(10 * std::numbers::pi / 180), 0.01);
  EXPECT_NEAR(t.HeightAt(2.5, -5), 0.3, 1e-9);     // hill top
  EXPECT_NEAR(t.HeightAt(3.5, -5), 0.15, 1e-3);    // halfway down
  EXPECT_NEAR(t.HeightAt(8.0, 0.5), 0.05, 1e-9);   // box turned by 90 deg
  EXPECT_NEAR(t.HeightAt(8.3, 0.5), 0.0, 1e-9);
}

TEST(CourseTest, ObstacleFieldIsDeterministicPerSeed) {
  const std::string doc = R"(
path: [[0, 0], [5, 0]]
elements:
  - {type: obstacle_field, at: [1, 0], length: 2, width: 2, density: 3, max_height: 0.2, seed: S}
)";
  auto with = [&](const std::string& seed) {
    std::string d = doc;
    d.replace(d.find("S}"), 1, seed);
    return Parse(d);
  };
  const Course a = with("5"), b = with("5"), c = with("6");
  ASSERT_EQ(a.boxes.size(), 12u);
  EXPECT_EQ(a.boxes[3].centre, b.boxes[3].centre);
  EXPECT_NE(a.boxes[3].centre, c.boxes[3].centre);
}

TEST(CourseTest, BadFilesNameFileLineAndField) {
  Result<Course> c = ParseCourse("path: [[0, 0], [5, 0]]\nelements:\n  - {type: volcano, at: [1, 0]}\n",
                                 "bad.yml");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(c.status().details().at("field"), "/elements/0/type");
  EXPECT_EQ(c.status().details().at("line"), "3");
  EXPECT_EQ(c.status().details().at("file"), "bad.yml");

  c = ParseCourse("path: [[0, 0], [5, 0]]\nelements:\n  - {type: step, at: [1, 0], height: 0.1, length: x}\n",
                  "bad.yml");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().details().at("field"), "/elements/0/length");
  EXPECT_FALSE(ParseCourse("path: [[0, 0]]\n", "p.yml").ok());
  EXPECT_FALSE(ParseCourse("path: [[0, 0], [1, .nan]]\n", "p.yml").ok());
  EXPECT_FALSE(ParseCourse("path: [[0, 0], [1, 1]\n", "p.yml").ok()) << "malformed YAML";
}

TEST(ConfigurationFileTest, ShippedConfigurationsLoad) {
  for (const std::string& name : ListDataFiles("configurations")) {
    Result<NamedGait> g = LoadConfiguration(name);
    ASSERT_TRUE(g.ok()) << g.status().ToString();
    EXPECT_EQ(g->name, name);
    EXPECT_TRUE(g->ignored.empty()) << name;
  }
  Result<NamedGait> h = LoadConfiguration("handcrafted");
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->params, GaitParams{}) << "the handcrafted file is the table's defaults";
  EXPECT_EQ(LoadConfiguration("no_such_pattern").status().code(), StatusCode::kNotFound);
}

TEST(ConfigurationFileTest, BadParameterNamesItsLine) {
  Result<NamedGait> g = ParseConfiguration(
      "name: x\nparameters:\n  walking_speed:\n    SpeedX: fast\n", "c.yml");
  ASSERT_FALSE(g.ok());
  EXPECT_EQ(g.status().details().at("field"), "/parameters/walking_speed.SpeedX");
  EXPECT_EQ(g.status().details().at("line"), "4");
  g = ParseConfiguration("name: x\nparameters: {posture: {LegWidth: 2}}\n", "c.yml");
  ASSERT_FALSE(g.ok());
  EXPECT_EQ(g.status().details().at("field"), "/parameters/posture.LegWidth");
}

}  // namespace
}  // namespace bblib::sim
