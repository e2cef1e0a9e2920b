// The paper's YAML (SPEC section 2) through ImportFiles: exact numbers, referenced files, units,
// aliases, idempotent digests, and every error naming file, line and field.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/sha256.h"
#include "protocol/import.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

using testing::TempDir;
using testing::WriteFile;

std::string PaperDir() { return std::string(BBLIB_TEST_DATA_DIR) + "/paper"; }

std::string Detail(const Status& status, const std::string& key) {
  auto it = status.details().find(key);
  return it == status.details().end() ? "" : it->second;
}

const Behavior* FindBehavior(const CaseBaseContent& content, const std::string& name) {
  for (const auto& b : content.behaviors) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

// A temp folder with the paper's files and an extra file `name` with `text`.
std::string WithFile(const TempDir& dir, const std::string& name, const std::string& text) {
  for (const char* file : {"topology_0.yml", "planar_rigid_noSlope.yml"}) {
    WriteFile(dir.File(file), testing::ReadFile(PaperDir() + "/" + file));
  }
  WriteFile(dir.File(name), text);
  return dir.File(name);
}

const char* kEvaluation = R"(name: conf
merge type: wta
behaviors:
  planar_pattern: 1
context evaluations:
  - setup: real
    evaluations: 10
    state: {step hazard: 0.0, slope x: 0, slope y: 0, roughness: 0.1}
    performance:
      velocity x: [45, 3, mm/s]
)";

TEST(PaperImportTest, ImportsThePaperExampleWithExactNumbers) {
  Schema schema = ReferenceHexapodSchema();
  std::string path = PaperDir() + "/paper_example.yml";
  Result<LibraryContent> result = ImportFiles({path}, schema, {});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->casebases.size(), 1u);
  const CaseBaseContent& content = result->casebases[0];
  EXPECT_EQ(content.schema, schema);

  const Behavior* pattern = FindBehavior(content, "planar_pattern");
  ASSERT_NE(pattern, nullptr);
  EXPECT_EQ(pattern->kind, BehaviorKind::kParameter);
  EXPECT_EQ(pattern->parameters.size(), 10u);
  EXPECT_EQ(pattern->parameters.at("walking_speed.SpeedX"), 50);
  EXPECT_EQ(pattern->parameters.at("walking_speed.LengthFactor"), 0.51);
  EXPECT_EQ(pattern->parameters.at("posture.BodyLean"), 10.0);
  EXPECT_EQ(pattern->parameters.at("walking_speed.PhaseShift"), 0.0);
  ASSERT_NE(FindBehavior(content, "planar_rigid_pattern3"), nullptr);
  const Behavior* topology = FindBehavior(content, "topology_0");  // named by the file's stem
  ASSERT_NE(topology, nullptr);
  EXPECT_EQ(topology->kind, BehaviorKind::kGraph);
  EXPECT_EQ(topology->graph.nodes.size(), 5u);

  ASSERT_EQ(content.configurations.size(), 1u);
  const ConfigurationSpec& c = content.configurations[0];
  EXPECT_EQ(c.name, "planar_rigid_test3");
  EXPECT_EQ(c.topology, "topology_0");
  EXPECT_EQ(c.merge_type, "wta");
  EXPECT_EQ(c.behaviors,
            (std::vector<std::pair<std::string, double>>{{"planar_rigid_pattern3", 1}}));

  ASSERT_EQ(content.aggregates.size(), 1u);
  const Aggregate& a = content.aggregates[0];
  EXPECT_EQ(a.configuration, "planar_rigid_test3");
  EXPECT_EQ(a.setup, "real");
  EXPECT_EQ(a.source, "paper_example");  // the file's stem when no source is given
  EXPECT_EQ(a.stats.n, 53);
  EXPECT_EQ(a.stats.failures, 0);
  // planar_rigid_noSlope.yml: step hazard 0.0, slope x 0, slope y 0, roughness 0.1.
  EXPECT_EQ(a.context, Context::Discretize(schema, {0.0, 0, 0, 0.1}));
  EXPECT_EQ(a.context.bins, (std::vector<int>{15, 8, 8, 1}));
  std::string text = testing::ReadFile(path);
  EXPECT_EQ(a.digest, Sha256Hex(text + std::string(1, '\0') + "2" + std::string(1, '\0') + "0"));

  ASSERT_EQ(a.stats.features.size(), schema.performance.size());
  const FeatureStats& vx = a.stats.features[schema.FindPerformance("velocity_x")];
  EXPECT_EQ(vx.count, 53);
  EXPECT_EQ(vx.mean, 45);
  EXPECT_EQ(vx.m2, 3.0 * 3.0 * 53);  // m2 = std^2 * n
  EXPECT_EQ(vx.cycle_count, 53);
  EXPECT_EQ(vx.cycle_mean, 0);  // no fourth element: cycle std 0
  const FeatureStats& power = a.stats.features[schema.FindPerformance("power")];
  EXPECT_EQ(power.mean, 119);  // through the alias `power consumption`
  EXPECT_EQ(power.m2, 7.0 * 7.0 * 53);
  const FeatureStats& turn = a.stats.features[schema.FindPerformance("turn_rate")];
  EXPECT_EQ(turn.count, 53);  // °/s converts to deg/s with factor 1
  EXPECT_EQ(turn.mean, 0);
  const FeatureStats& epd = a.stats.features[schema.FindPerformance("epd")];
  EXPECT_EQ(epd.mean, 0.73);
  EXPECT_EQ(epd.m2, 0.1 * 0.1 * 53);
  EXPECT_EQ(a.stats.features[schema.FindPerformance("body_width")].mean, 890);  // mm -> mm
  EXPECT_TRUE(a.stats.features[schema.FindPerformance("dsa")].empty());         // not in the paper
  EXPECT_TRUE(a.stats.features[schema.FindPerformance("body_vibration")].empty());
}

TEST(PaperImportTest, ImportingTheSameFileTwiceGivesTheSameDigests) {
  Schema schema = ReferenceHexapodSchema();
  std::string path = PaperDir() + "/paper_example.yml";
  Result<LibraryContent> once = ImportFiles({path}, schema, {});
  Result<LibraryContent> twice = ImportFiles({path, path}, schema, {.source = "op1"});
  ASSERT_TRUE(once.ok() && twice.ok()) << twice.status().ToString();
  ASSERT_EQ(twice->casebases[0].aggregates.size(), 1u);
  EXPECT_EQ(twice->casebases[0].behaviors.size(), 3u);
  EXPECT_EQ(twice->casebases[0].aggregates[0].digest, once->casebases[0].aggregates[0].digest);
  EXPECT_EQ(twice->casebases[0].aggregates[0].source, "op1");
}

TEST(PaperImportTest, ConvertsUnitsScalingMeanAndStd) {
  Schema schema = ReferenceHexapodSchema();
  TempDir dir;
  std::string text = std::string(kEvaluation) +
                     "      body width: [0.89, 0.002, m, 0.001]\n"
                     "      power: [0.119, 0.007, kW]\n"
                     "      turn rate: [0.01, 0, rad/s]\n";
  Result<LibraryContent> result = ImportFiles({WithFile(dir, "conf.yml", text)}, schema, {});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  const Aggregate& a = result->casebases[0].aggregates[0];
  const FeatureStats& width = a.stats.features[schema.FindPerformance("body_width")];
  EXPECT_EQ(width.mean, 0.89 * 1000);
  EXPECT_EQ(width.m2, (0.002 * 1000) * (0.002 * 1000) * 10);
  EXPECT_EQ(width.cycle_mean, 0.001 * 1000);
  EXPECT_DOUBLE_EQ(a.stats.features[schema.FindPerformance("power")].mean, 119);
  EXPECT_DOUBLE_EQ(a.stats.features[schema.FindPerformance("turn_rate")].mean,
                   0.01 * 180 / 3.141592653589793);
}

TEST(PaperImportTest, AUnitThatDoesNotConvertNamesTheFeature) {
  Schema schema = ReferenceHexapodSchema();
  TempDir dir;
  std::string text = std::string(kEvaluation) + "      ssm: [145, 0, W]\n";
  std::string path = WithFile(dir, "conf.yml", text);
  Status status = ImportFiles({path}, schema, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_NE(status.message().find("unit 'W' of performance feature 'ssm' does not convert to 'mm'"),
            std::string::npos)
      << status.ToString();
  EXPECT_EQ(Detail(status, "file"), path);
  EXPECT_EQ(Detail(status, "line"), "11");
  EXPECT_EQ(Detail(status, "field"), "/context evaluations/0/performance/ssm/2");
}

TEST(PaperImportTest, FeatureNamesWithSpacesUnderscoresAndCase) {
  Schema schema = ReferenceHexapodSchema();
  TempDir dir;
  std::string text = R"(name: conf
behaviors: {planar_pattern: 1}
context evaluations:
  - setup: sim
    evaluations: 4
    failures: 1
    state: {Step Hazard: 0.1, slope_x: 10, SLOPE Y: -5, roughness: 0.3}
    performance:
      Velocity_X: [10, 1, mm/s]
      body   height: [200, 0, mm]
)";
  Result<LibraryContent> result = ImportFiles({WithFile(dir, "conf.yml", text)}, schema, {});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  const Aggregate& a = result->casebases[0].aggregates[0];
  EXPECT_EQ(a.context, Context::Discretize(schema, {0.1, 10, -5, 0.3}));
  EXPECT_EQ(a.stats.failures, 1);
  EXPECT_EQ(a.stats.features[0].mean, 10);
  EXPECT_EQ(a.stats.features[3].mean, 200);
  EXPECT_EQ(result->casebases[0].configurations[0].merge_type, "wta");  // the default
}

TEST(PaperImportTest, MissingReferencedFileNamesItWithTheLine) {
  Schema schema = ReferenceHexapodSchema();
  TempDir dir;
  std::string text = testing::ReadFile(PaperDir() + "/paper_example.yml");
  WriteFile(dir.File("topology_0.yml"), testing::ReadFile(PaperDir() + "/topology_0.yml"));
  WriteFile(dir.File("paper.yml"), text);  // planar_rigid_noSlope.yml is missing
  Status status = ImportFiles({dir.File("paper.yml")}, schema, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kNotFound);
  EXPECT_NE(status.message().find("referenced file 'planar_rigid_noSlope.yml' not found"),
            std::string::npos)
      << status.ToString();
  EXPECT_EQ(Detail(status, "file"), dir.File("paper.yml"));
  EXPECT_EQ(Detail(status, "field"), "/context evaluations/0/state");
  EXPECT_EQ(Detail(status, "document"), "2");
  EXPECT_EQ(Detail(status, "line"), "29");  // the `state:` line
  EXPECT_EQ(Detail(status, "referenced"), dir.File("planar_rigid_noSlope.yml"));

  Status topology = ImportFiles({WithFile(dir, "t.yml",
                                          "name: c\ntopology: nowhere.yml\n"
                                          "behaviors: {a: 1}\n")},
                                schema, {})
                        .status();
  EXPECT_EQ(topology.code(), StatusCode::kNotFound);
  EXPECT_EQ(Detail(topology, "field"), "/topology");
  EXPECT_EQ(Detail(topology, "line"), "2");

  Status top = ImportFiles({dir.File("absent.yml")}, schema, {}).status();
  EXPECT_EQ(top.code(), StatusCode::kNotFound);
  EXPECT_EQ(Detail(top, "file"), dir.File("absent.yml"));
}

TEST(PaperImportTest, MalformedYamlNamesFileAndLine) {
  Schema schema = ReferenceHexapodSchema();
  TempDir dir;
  std::string path = WithFile(dir, "bad.yml", "name: conf\nbehaviors: {a: 1\ncontext: [\n");
  Status status = ImportFiles({path}, schema, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("malformed YAML"), std::string::npos);
  EXPECT_EQ(Detail(status, "file"), path);
  EXPECT_FALSE(Detail(status, "line").empty());

  // A malformed referenced state file names that file.
  WriteFile(dir.File("state.yml"), "step hazard: [0\n");
  std::string text = kEvaluation;
  text.replace(text.find("{step hazard: 0.0, slope x: 0, slope y: 0, roughness: 0.1}"), 58,
               "state.yml");
  status = ImportFiles({WithFile(dir, "c.yml", text)}, schema, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Detail(status, "file"), dir.File("state.yml"));
}

TEST(PaperImportTest, UnknownFeaturesWrongTypesAndBadCountsNameTheField) {
  Schema schema = ReferenceHexapodSchema();
  TempDir dir;
  struct Case {
    std::string from, to;
    StatusCode code;
    std::string field, line, message;
  };
  std::vector<Case> cases = {
      {"slope y: 0", "gravity: 0", StatusCode::kUnprocessable,
       "/context evaluations/0/state/gravity", "8", "unknown state feature 'gravity'"},
      {"velocity x: [45, 3, mm/s]", "speed: [45, 3, mm/s]", StatusCode::kUnprocessable,
       "/context evaluations/0/performance/speed", "10", "unknown performance feature 'speed'"},
      {"velocity x: [45, 3, mm/s]", "velocity x: [fast, 3, mm/s]", StatusCode::kInvalidArgument,
       "/context evaluations/0/performance/velocity x/0", "10", "expected a number"},
      {"velocity x: [45, 3, mm/s]", "velocity x: [45, 3]", StatusCode::kInvalidArgument,
       "/context evaluations/0/performance/velocity x", "10", "[mean, std, unit]"},
      {"velocity x: [45, 3, mm/s]", "velocity x: [.nan, 3, mm/s]", StatusCode::kInvalidArgument,
       "/context evaluations/0/performance/velocity x/0", "10", "finite"},
      {"velocity x: [45, 3, mm/s]", "velocity x: [45, -3, mm/s]", StatusCode::kUnprocessable,
       "/context evaluations/0/performance/velocity x/1", "10", "std must be >= 0"},
      {"evaluations: 10", "evaluations: -5", StatusCode::kInvalidArgument,
       "/context evaluations/0/evaluations", "7", "expected an integer"},
      {"evaluations: 10", "evaluations: 3.9", StatusCode::kInvalidArgument,
       "/context evaluations/0/evaluations", "7", "expected an integer"},
      {"evaluations: 10", "evaluations: 0", StatusCode::kInvalidArgument,
       "/context evaluations/0/evaluations", "7", "expected an integer in [1, "},
      {"evaluations: 10", "evaluations: 10\n    failures: 11", StatusCode::kInvalidArgument,
       "/context evaluations/0/failures", "8", "expected an integer in [0, 10]"},
      {"setup: real", "setup: 'bad setup'", StatusCode::kUnprocessable,
       "/context evaluations/0/setup", "6", "setup"},
      {"merge type: wta", "merge type: vote", StatusCode::kUnprocessable, "/merge_type", "",
       "unknown merge type"},
      {"merge type: wta", "colour: red", StatusCode::kInvalidArgument, "/colour", "2",
       "unknown field"},
  };
  for (const auto& c : cases) {
    std::string text = kEvaluation;
    std::size_t at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, c.from.size(), c.to);
    std::string path = WithFile(dir, "case.yml", text);
    Status status = ImportFiles({path}, schema, {}).status();
    EXPECT_EQ(status.code(), c.code) << c.to << ": " << status.ToString();
    EXPECT_EQ(Detail(status, "field"), c.field) << c.to;
    EXPECT_EQ(Detail(status, "file"), path) << c.to;
    if (!c.line.empty()) {
      EXPECT_EQ(Detail(status, "line"), c.line) << c.to;
    }
    EXPECT_NE(status.message().find(c.message), std::string::npos)
        << c.to << ": " << status.message();
  }
}

TEST(PaperImportTest, HugeAndDeepDocumentsAreRefused) {
  Schema schema = ReferenceHexapodSchema();
  TempDir dir;
  std::string deep = "name: p\ntype: parameter behavior\nparameters: ";
  for (int i = 0; i < 200; ++i) deep += "{a: ";
  deep += "1" + std::string(200, '}') + "\n";
  Status status = ImportFiles({WithFile(dir, "deep.yml", deep)}, schema, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("nesting deeper"), std::string::npos) << status.ToString();

  std::string flow = "name: p\ntype: parameter behavior\nparameters: " + std::string(100000, '[') +
                     std::string(100000, ']') + "\n";
  status = ImportFiles({WithFile(dir, "flow.yml", flow)}, schema, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("malformed YAML"), std::string::npos) << status.ToString();

  // Alias expansion ("billion laughs") is capped by the size of the text.
  std::string laughs = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  char prev = 'a';
  for (char name = 'b'; name <= 'j'; ++name) {
    laughs += std::string(1, name) + ": &" + name + " [";
    for (int i = 0; i < 10; ++i) laughs += std::string(i ? ", *" : "*") + prev;
    laughs += "]\n";
    prev = name;
  }
  laughs += "name: p\ntype: parameter behavior\nparameters: {x: 1}\n";
  status = ImportFiles({WithFile(dir, "laughs.yml", laughs)}, schema, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("too many nodes"), std::string::npos) << status.ToString();
}

TEST(PaperImportTest, ParameterBehaviorErrorsAndKindChecks) {
  Schema schema = ReferenceHexapodSchema();
  TempDir dir;
  std::string path = WithFile(dir, "p.yml",
                              "name: p\ntype: parameter behavior\nparameters:\n"
                              "  walking_speed: {SpeedX: fast}\n");
  Status status = ImportFiles({path}, schema, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Detail(status, "field"), "/parameters/walking_speed/SpeedX");
  EXPECT_EQ(Detail(status, "line"), "4");

  status =
      ImportFiles({WithFile(dir, "q.yml", "name: p\ntype: neural net\n")}, schema, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Detail(status, "field"), "/type");

  // A configuration whose topology is a parameter behavior of the same import.
  std::string mixed =
      "name: p\ntype: parameter behavior\nparameters: {x: 1}\n---\n"
      "name: c\ntopology: p\nbehaviors: {p: 1}\n";
  status = ImportFiles({WithFile(dir, "m.yml", mixed)}, schema, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_NE(status.message().find("is not a graph behavior"), std::string::npos);

  // Two different behaviors with one name in one import.
  std::string a = WithFile(dir, "a.yml", "name: p\ntype: parameter behavior\nparameters: {x: 1}\n");
  std::string b = WithFile(dir, "b.yml", "name: p\ntype: parameter behavior\nparameters: {x: 2}\n");
  status = ImportFiles({a, b}, schema, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_NE(status.message().find("defined twice"), std::string::npos);
}

TEST(PaperImportTest, BagelGraphFilesBecomeGraphBehaviorsNamedByStem) {
  Schema schema = ReferenceHexapodSchema();
  std::string path = std::string(BBLIB_TEST_DATA_DIR) + "/bagel/gui_test_graph.yml";
  Result<LibraryContent> result = ImportFiles({path}, schema, {});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->casebases[0].behaviors.size(), 1u);
  EXPECT_EQ(result->casebases[0].behaviors[0].name, "gui_test_graph");
  EXPECT_EQ(result->casebases[0].behaviors[0].kind, BehaviorKind::kGraph);
  EXPECT_EQ(DetectImportKind(testing::ReadFile(path)), ImportKind::kBagelGraph);
}

TEST(PaperImportTest, ImportTextRefusesReferencedFiles) {
  Schema schema = ReferenceHexapodSchema();
  std::string text = testing::ReadFile(PaperDir() + "/paper_example.yml");
  Status status = ImportText(text, "body", schema, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_NE(status.message().find("cannot be resolved"), std::string::npos);
  EXPECT_EQ(Detail(status, "field"), "/topology");
  Result<LibraryContent> inline_ok = ImportText(kEvaluation, "body", schema, {});
  ASSERT_TRUE(inline_ok.ok()) << inline_ok.status().ToString();
  EXPECT_EQ(inline_ok->casebases[0].aggregates[0].source, "body");
}

TEST(PaperImportTest, ShippedExamplesImport) {
  Schema schema = ReferenceHexapodSchema();
  std::string dir = std::string(BBLIB_SOURCE_DIR) + "/data/examples";
  Result<LibraryContent> result =
      ImportFiles({dir + "/paper_example.yml", dir + "/walking_patterns.yml"}, schema, {});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  const CaseBaseContent& content = result->casebases[0];
  EXPECT_EQ(content.behaviors.size(), 3u + 5u);
  EXPECT_EQ(content.configurations.size(), 1u + 5u);
  EXPECT_EQ(content.aggregates.size(), 1u + 11u);
  for (const auto& b : content.behaviors) {
    EXPECT_TRUE(b.CheckRanges(schema).ok()) << b.name << ": " << b.CheckRanges(schema).ToString();
  }
}

}  // namespace
}  // namespace bblib
