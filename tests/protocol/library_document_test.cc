// The library document (docs/library_format.md): bit-exact round trips in JSON and YAML,
// byte-identical re-encoding, and the error paths.
#include "protocol/library_document.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "protocol/bagel_yaml.h"
#include "protocol/import.h"
#include "protocol/schema_file.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

std::string Detail(const Status& status, const std::string& key) {
  auto it = status.details().find(key);
  return it == status.details().end() ? "" : it->second;
}

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b) ||
         (std::isnan(a) && std::isnan(b));
}

void ExpectSameStats(const FeatureStats& a, const FeatureStats& b, const std::string& what) {
  EXPECT_EQ(a.count, b.count) << what;
  EXPECT_EQ(a.cycle_count, b.cycle_count) << what;
  EXPECT_TRUE(SameBits(a.mean, b.mean)) << what << ": " << a.mean << " vs " << b.mean;
  EXPECT_TRUE(SameBits(a.m2, b.m2)) << what << ": " << a.m2 << " vs " << b.m2;
  EXPECT_TRUE(SameBits(a.cycle_mean, b.cycle_mean)) << what;
}

// Field-by-field equality with bit-exact doubles (NaN = absent compares equal to NaN).
void ExpectSameContent(const LibraryContent& x, const LibraryContent& y) {
  ASSERT_EQ(x.casebases.size(), y.casebases.size());
  for (std::size_t c = 0; c < x.casebases.size(); ++c) {
    const CaseBaseContent& a = x.casebases[c];
    const CaseBaseContent& b = y.casebases[c];
    EXPECT_EQ(a.schema, b.schema);
    ASSERT_EQ(a.behaviors.size(), b.behaviors.size());
    for (std::size_t i = 0; i < a.behaviors.size(); ++i) {
      const Behavior& p = a.behaviors[i];
      const Behavior& q = b.behaviors[i];
      EXPECT_EQ(p.name, q.name);
      EXPECT_EQ(p.aliases, q.aliases);
      EXPECT_EQ(p.kind, q.kind);
      EXPECT_EQ(p.graph, q.graph) << p.name;
      ASSERT_EQ(p.parameters.size(), q.parameters.size());
      for (auto it = p.parameters.begin(), jt = q.parameters.begin(); it != p.parameters.end();
           ++it, ++jt) {
        EXPECT_EQ(it->first, jt->first);
        EXPECT_TRUE(SameBits(it->second, jt->second)) << it->first << ": " << it->second;
      }
      EXPECT_EQ(p.Hash(), q.Hash());
    }
    ASSERT_EQ(a.configurations.size(), b.configurations.size());
    for (std::size_t i = 0; i < a.configurations.size(); ++i) {
      EXPECT_EQ(a.configurations[i].name, b.configurations[i].name);
      EXPECT_EQ(a.configurations[i].aliases, b.configurations[i].aliases);
      EXPECT_EQ(a.configurations[i].topology, b.configurations[i].topology);
      EXPECT_EQ(a.configurations[i].behaviors, b.configurations[i].behaviors);
      EXPECT_EQ(a.configurations[i].merge_type, b.configurations[i].merge_type);
    }
    ASSERT_EQ(a.experiences.size(), b.experiences.size());
    for (std::size_t i = 0; i < a.experiences.size(); ++i) {
      const Experience& p = a.experiences[i];
      const Experience& q = b.experiences[i];
      EXPECT_EQ(p.experience_id, q.experience_id);
      EXPECT_EQ(p.origin, q.origin);
      EXPECT_EQ(p.configuration, q.configuration);
      EXPECT_EQ(p.setup, q.setup);
      EXPECT_EQ(p.source, q.source);
      EXPECT_EQ(p.outcome, q.outcome);
      EXPECT_EQ(p.committed_at_ms, q.committed_at_ms);
      ASSERT_EQ(p.state.size(), q.state.size());
      for (std::size_t k = 0; k < p.state.size(); ++k) {
        EXPECT_TRUE(SameBits(p.state[k], q.state[k])) << p.state[k] << " vs " << q.state[k];
      }
      ASSERT_EQ(p.performance.size(), q.performance.size());
      for (std::size_t k = 0; k < p.performance.size(); ++k) {
        EXPECT_TRUE(SameBits(p.performance[k].mean, q.performance[k].mean));
        EXPECT_TRUE(SameBits(p.performance[k].std, q.performance[k].std));
      }
    }
    ASSERT_EQ(a.aggregates.size(), b.aggregates.size());
    for (std::size_t i = 0; i < a.aggregates.size(); ++i) {
      const Aggregate& p = a.aggregates[i];
      const Aggregate& q = b.aggregates[i];
      EXPECT_EQ(p.digest, q.digest);
      EXPECT_EQ(p.configuration, q.configuration);
      EXPECT_EQ(p.setup, q.setup);
      EXPECT_EQ(p.source, q.source);
      EXPECT_EQ(p.committed_at_ms, q.committed_at_ms);
      EXPECT_EQ(p.context, q.context);
      EXPECT_EQ(p.stats.n, q.stats.n);
      EXPECT_EQ(p.stats.failures, q.stats.failures);
      ASSERT_EQ(p.stats.features.size(), q.stats.features.size());
      for (std::size_t k = 0; k < p.stats.features.size(); ++k) {
        ExpectSameStats(p.stats.features[k], q.stats.features[k], p.digest);
      }
    }
  }
}

// Random content with doubles drawn from all finite bit patterns (fixed seed).
class ContentGenerator {
 public:
  explicit ContentGenerator(std::uint64_t seed) : rng_(seed) {}

  double AnyDouble() {
    while (true) {
      double x = std::bit_cast<double>(rng_());
      if (std::isfinite(x)) return x;
    }
  }
  double NonNegative() { return std::fabs(AnyDouble()); }
  std::int64_t Int(std::int64_t lo, std::int64_t hi) {
    return std::uniform_int_distribution<std::int64_t>(lo, hi)(rng_);
  }
  bool Coin() { return Int(0, 1) == 1; }
  std::string Hex64() {
    static const char* kHex = "0123456789abcdef";
    std::string out;
    for (int i = 0; i < 64; ++i) out.push_back(kHex[Int(0, 15)]);
    return out;
  }

  CaseBaseContent Make(const Schema& schema, int size) {
    CaseBaseContent c;
    c.schema = schema;
    for (int i = 0; i < size; ++i) {
      Behavior b;
      b.name = "pattern_" + std::to_string(i) + (i == 1 ? " with: odd \"name\" #1" : "");
      if (i == 2) b.aliases = {"alias_b", "123"};
      b.parameters = {{"walking_speed.SpeedX", AnyDouble()},
                      {"walking_speed.LengthFactor", -0.0},
                      {"posture.BodyHeight", AnyDouble()},
                      {"a.b.c.d", 5e-324},
                      {"top", 1e308}};
      c.behaviors.push_back(std::move(b));
    }
    std::string graph_text =
        testing::ReadFile(std::string(BBLIB_TEST_DATA_DIR) + "/paper/topology_0.yml");
    Result<Graph> graph = ParseBagelGraph(graph_text, "topology_0.yml");
    EXPECT_TRUE(graph.ok()) << graph.status().ToString();
    Behavior topology;
    topology.name = "topology_0";
    topology.kind = BehaviorKind::kGraph;
    topology.graph = graph.ok() ? *graph : Graph{};
    c.behaviors.push_back(topology);
    std::sort(c.behaviors.begin(), c.behaviors.end(),
              [](const Behavior& a, const Behavior& b) { return a.name < b.name; });
    for (int i = 0; i < size; ++i) {
      ConfigurationSpec spec;
      spec.name = "conf_" + std::to_string(i);
      spec.topology = i % 2 == 0 ? "topology_0" : "";
      spec.behaviors = {{"pattern_0", AnyDouble() > 0 ? 1.0 : 0.25}, {"pattern_2", NonNegative()}};
      spec.merge_type = i % 2 == 0 ? "wta" : "weighted";
      if (i == 0) spec.aliases = {"first"};
      c.configurations.push_back(spec);
    }
    for (int i = 0; i < 3 * size; ++i) {
      Experience e;
      e.origin = i % 3 == 0 ? "" : "0f4c1c8e-uuid-" + std::to_string(i % 2);
      e.experience_id = "run-" + std::to_string(1000 + i);
      e.configuration = "conf_" + std::to_string(i % size);
      e.setup = i % 2 ? "sim:ode-v1" : "real";
      e.source = "op" + std::to_string(i % 5);
      e.outcome = i % 4 == 0 ? Outcome::kFailure : Outcome::kOk;
      e.committed_at_ms = Int(0, std::int64_t{1} << 62);
      for (std::size_t k = 0; k < schema.state.size(); ++k) {
        e.state.push_back(k == 3 && i % 3 == 0 ? kAbsent : AnyDouble());
      }
      for (std::size_t k = 0; k < schema.performance.size(); ++k) {
        PerformanceValue v;
        if (!(k == 6 && i % 2 == 0)) v.mean = AnyDouble();
        if (!std::isnan(v.mean) && Coin()) v.std = NonNegative();
        e.performance.push_back(v);
      }
      c.experiences.push_back(std::move(e));
    }
    std::sort(c.experiences.begin(), c.experiences.end(),
              [](const Experience& a, const Experience& b) {
                return std::tie(a.origin, a.experience_id) < std::tie(b.origin, b.experience_id);
              });
    for (int i = 0; i < 2 * size; ++i) {
      Aggregate a;
      a.digest = Hex64();
      a.configuration = "conf_" + std::to_string(i % size);
      a.setup = "sim";
      a.source = i % 2 ? "paper_example" : "";
      a.committed_at_ms = Int(0, 2000000000000);
      for (const auto& f : schema.state) {
        a.context.bins.push_back(i % 5 == 0 && f.name == "roughness"
                                     ? Context::kMissing
                                     : static_cast<int>(Int(0, f.MaxBin())));
      }
      a.stats.n = Int(1, 1000000);
      a.stats.failures = Int(0, a.stats.n);
      for (std::size_t k = 0; k < schema.performance.size(); ++k) {
        FeatureStats f;
        if (k != 2) {
          f.count = Int(1, a.stats.n);
          f.mean = AnyDouble();
          f.m2 = NonNegative();
          f.cycle_count = Int(0, f.count);
          f.cycle_mean = NonNegative();
        }
        a.stats.features.push_back(f);
      }
      a.stats.features[1] = FeatureStats::FromAggregate(a.stats.n, 45, 3, 0);
      c.aggregates.push_back(std::move(a));
    }
    std::sort(c.aggregates.begin(), c.aggregates.end(),
              [](const Aggregate& a, const Aggregate& b) { return a.digest < b.digest; });
    return c;
  }

 private:
  std::mt19937_64 rng_;
};

Schema PentapodSchema() {
  Schema s = ReferenceHexapodSchema();
  s.name = "pentapod";
  s.state.pop_back();
  s.parameters.clear();
  return s;
}

LibraryContent MakeLibrary(std::uint64_t seed) {
  ContentGenerator generator(seed);
  LibraryContent content;
  content.casebases.push_back(generator.Make(ReferenceHexapodSchema(), 4));
  content.casebases.push_back(generator.Make(PentapodSchema(), 2));
  std::sort(content.casebases.begin(), content.casebases.end(),
            [](const auto& a, const auto& b) { return a.schema.name < b.schema.name; });
  return content;
}

TEST(LibraryDocumentTest, JsonRoundTripIsBitExactAndByteIdentical) {
  LibraryContent content = MakeLibrary(42);
  std::string text = EncodeLibraryDocument(content, DocumentFormat::kJson);
  EXPECT_EQ(EncodeLibraryDocument(content, DocumentFormat::kJson), text);
  Result<LibraryContent> back = DecodeLibraryDocument(text, "lib.json");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameContent(content, *back);
  EXPECT_EQ(EncodeLibraryDocument(*back, DocumentFormat::kJson), text);
  EXPECT_TRUE(LooksLikeLibraryDocument(text));
  EXPECT_EQ(DetectImportKind(text), ImportKind::kLibraryDocument);
}

TEST(LibraryDocumentTest, YamlRoundTripIsBitExactAndByteIdentical) {
  LibraryContent content = MakeLibrary(7);
  std::string text = EncodeLibraryDocument(content, DocumentFormat::kYaml);
  Result<LibraryContent> back = DecodeLibraryDocument(text, "lib.yml");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameContent(content, *back);
  EXPECT_EQ(EncodeLibraryDocument(*back, DocumentFormat::kYaml), text);
  // Across formats: YAML -> content -> JSON equals the direct JSON export.
  EXPECT_EQ(EncodeLibraryDocument(*back, DocumentFormat::kJson),
            EncodeLibraryDocument(content, DocumentFormat::kJson));
  EXPECT_TRUE(LooksLikeLibraryDocument(text));
}

TEST(LibraryDocumentTest, EncodingSortsEntries) {
  LibraryContent content = MakeLibrary(3);
  LibraryContent shuffled = content;
  for (auto& c : shuffled.casebases) {
    std::reverse(c.behaviors.begin(), c.behaviors.end());
    std::reverse(c.configurations.begin(), c.configurations.end());
    std::reverse(c.experiences.begin(), c.experiences.end());
    std::reverse(c.aggregates.begin(), c.aggregates.end());
  }
  std::reverse(shuffled.casebases.begin(), shuffled.casebases.end());
  for (auto format : {DocumentFormat::kJson, DocumentFormat::kYaml}) {
    EXPECT_EQ(EncodeLibraryDocument(shuffled, format), EncodeLibraryDocument(content, format));
  }
}

TEST(LibraryDocumentTest, EvaluationsAreWrittenForReadersAndIgnoredOnImport) {
  LibraryContent content = MakeLibrary(5);
  EvaluationRecord record;
  record.configuration = "conf_0";
  record.configuration_hash = "h";
  record.setup = "sim";
  record.context = content.casebases[0].aggregates[0].context;
  record.stats = content.casebases[0].aggregates[0].stats;
  EvaluationsByCaseBase evaluations = {{"hexapod", {record}}};
  std::string text = EncodeLibraryDocument(content, DocumentFormat::kJson, evaluations);
  EXPECT_NE(text.find("\"evaluations\""), std::string::npos);
  Result<LibraryContent> back = DecodeLibraryDocument(text, "lib.json");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameContent(content, *back);
}

TEST(LibraryDocumentTest, EveryBinCenterDiscretizesBackToItsBin) {
  Schema schema = ReferenceHexapodSchema();
  for (const auto& f : schema.state) {
    for (int bin = 0; bin <= f.MaxBin(); ++bin) EXPECT_EQ(f.Bin(f.BinCenter(bin)), bin) << f.name;
  }
}

TEST(LibraryDocumentTest, ImportFilesTakesTheTargetCaseBaseOfADocument) {
  testing::TempDir dir;
  LibraryContent content = MakeLibrary(11);
  testing::WriteFile(dir.File("lib.yml"), EncodeLibraryDocument(content, DocumentFormat::kYaml));
  Result<LibraryContent> hexapod = ImportFiles({dir.File("lib.yml")}, ReferenceHexapodSchema(), {});
  ASSERT_TRUE(hexapod.ok()) << hexapod.status().ToString();
  ASSERT_EQ(hexapod->casebases.size(), 1u);
  LibraryContent expected;
  expected.casebases.push_back(*content.Find("hexapod"));
  ExpectSameContent(expected, *hexapod);

  Schema other = ReferenceHexapodSchema();
  other.name = "octopod";
  Status status = ImportFiles({dir.File("lib.yml")}, other, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_NE(status.message().find("no case base 'octopod' (it has: hexapod, pentapod)"),
            std::string::npos)
      << status.ToString();

  Schema grown = ReferenceHexapodSchema();
  grown.state[0].step = 0.05;
  status = ImportFiles({dir.File("lib.yml")}, grown, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_NE(status.message().find("another schema"), std::string::npos);
  EXPECT_NE(status.message().find("step_hazard"), std::string::npos);
}

TEST(LibraryDocumentTest, ForeignAndNewerDocumentsAreRefused) {
  Status status = DecodeLibraryDocument(R"({"format": "other", "version": 1})", "x.json").status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Detail(status, "field"), "/format");
  EXPECT_EQ(Detail(status, "file"), "x.json");
  status = DecodeLibraryDocument(R"({"format": "bblib-library", "version": 2})", "x.json").status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_NE(status.message().find("newer"), std::string::npos);
  status = DecodeLibraryDocument(R"({"format": "bblib-library", "version": 1.5})", "x.json")
               .status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Detail(status, "field"), "/version");
  status = DecodeLibraryDocument("{\"format\": \"bblib-library\",", "x.json").status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("malformed JSON"), std::string::npos);
  EXPECT_EQ(Detail(status, "file"), "x.json");
  status = DecodeLibraryDocument("format: [\n", "x.yml").status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("malformed YAML"), std::string::npos);
  EXPECT_EQ(Detail(status, "file"), "x.yml");
  EXPECT_FALSE(Detail(status, "line").empty());
}

TEST(LibraryDocumentTest, BadEntriesNameFileLineAndField) {
  LibraryContent content = MakeLibrary(9);
  std::string yaml = EncodeLibraryDocument(content, DocumentFormat::kYaml);
  struct Case {
    std::string from, to;
    StatusCode code;
    std::string field_suffix, message;
  };
  std::vector<Case> cases = {
      {"\"n\": ", "\"n\": -", StatusCode::kInvalidArgument, "/n", "expected an integer"},
      {"failures: ", "failures: 0.5 #", StatusCode::kInvalidArgument, "/failures",
       "expected an integer"},
      {"slope_x: ", "gravity: ", StatusCode::kUnprocessable, "/gravity",
       "unknown state feature"},
      {" m2: ", " m2: .inf #", StatusCode::kInvalidArgument, "/m2", "finite"},
      {"digest: ", "digest: XYZ", StatusCode::kUnprocessable, "/digest", "hex"},
      {"setup: ", "setup: [sim] #", StatusCode::kInvalidArgument, "/setup", "expected a string"},
  };
  for (const auto& c : cases) {
    std::string text = yaml;
    std::size_t at = text.find(c.from, text.find("aggregates:"));
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, c.from.size(), c.to);
    std::size_t line = 1 + std::count(text.begin(), text.begin() + at, '\n');
    Status status = DecodeLibraryDocument(text, "lib.yml").status();
    EXPECT_EQ(status.code(), c.code) << c.to << ": " << status.ToString();
    std::string field = Detail(status, "field");
    EXPECT_EQ(field.rfind("/casebases/0/aggregates/0/", 0), 0u) << field;
    EXPECT_EQ(field.substr(field.size() - c.field_suffix.size()), c.field_suffix) << field;
    EXPECT_EQ(Detail(status, "file"), "lib.yml");
    EXPECT_EQ(Detail(status, "line"), std::to_string(line)) << c.to;
    EXPECT_NE(status.message().find(c.message), std::string::npos) << status.message();
  }
  std::string json = EncodeLibraryDocument(content, DocumentFormat::kJson);
  std::string text = json;
  std::size_t at = text.find("\"state\": {", text.find("\"experiences\":"));
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 10, "\"state\": {\"wind\": 1, ");
  Status status = DecodeLibraryDocument(text, "lib.json").status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Detail(status, "field"), "/casebases/0/experiences/0/state/wind");
  EXPECT_EQ(Detail(status, "file"), "lib.json");
  // The line of the field in the JSON text (found through yaml-cpp's marks).
  EXPECT_EQ(Detail(status, "line"), std::to_string(1 + std::count(text.begin(), text.begin() + at, '\n')));
}

}  // namespace
}  // namespace bblib

namespace bblib {
namespace {

TEST(SchemaDocumentTest, JsonAndYamlSchemaFiles) {
  std::string json = testing::ReadFile(std::string(BBLIB_SOURCE_DIR) + "/data/hexapod.schema.json");
  Result<Schema> schema = DecodeSchemaDocument(json, "hexapod.schema.json");
  ASSERT_TRUE(schema.ok()) << schema.status().ToString();
  EXPECT_EQ(*schema, ReferenceHexapodSchema());

  const char* yaml = R"(name: walker
state_features:
  - {name: slope x, unit: deg, min: -40, max: 40, step: 5}
performance_features:
  - {name: velocity x, unit: mm/s, min: -200, max: 200, kind: action}
  - {name: ratio, unit: 1, min: 0, max: 1, kind: meta, optimum: max}
)";
  Result<Schema> walker = DecodeSchemaDocument(yaml, "walker.yml");
  ASSERT_TRUE(walker.ok()) << walker.status().ToString();
  EXPECT_EQ(walker->state[0].name, "slope x");
  EXPECT_EQ(walker->performance[1].unit, "1");
  EXPECT_EQ(walker->performance[1].optimum, Optimum::kMax);

  std::string bad = yaml;
  bad.replace(bad.find("step: 5"), 7, "step: 0");
  Status status = DecodeSchemaDocument(bad, "walker.yml").status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Detail(status, "field"), "/state_features/0/step");
  EXPECT_EQ(Detail(status, "file"), "walker.yml");
  EXPECT_EQ(Detail(status, "line"), "3");
}

}  // namespace
}  // namespace bblib

namespace bblib {
namespace {

TEST(SchemaFileTest, LoadsTheShippedSchemaAndNamesAMissingFile) {
  Result<Schema> schema = LoadSchemaFile(std::string(BBLIB_SOURCE_DIR) + "/data/hexapod.schema.json");
  ASSERT_TRUE(schema.ok()) << schema.status().ToString();
  EXPECT_EQ(*schema, ReferenceHexapodSchema());
  Status missing = LoadSchemaFile("/nonexistent/x.yml").status();
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
  EXPECT_EQ(Detail(missing, "file"), "/nonexistent/x.yml");
}

}  // namespace
}  // namespace bblib
