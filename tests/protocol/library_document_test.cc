// The library document (docs/library_format.md): bit-exact round trips in JSON and YAML,
// byte-identical re-encoding, and the error paths.
#include "protocol/library_document.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "protocol/import.h"
#include "protocol/schema_file.h"
#include "tests/protocol/library_content.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

std::string Detail(const Status& status, const std::string& key) {
  auto it = status.details().find(key);
  return it == status.details().end() ? "" : it->second;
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
  status =
      DecodeLibraryDocument(R"({"format": "bblib-library", "version": 1.5})", "x.json").status();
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
      {"slope_x: ", "gravity: ", StatusCode::kUnprocessable, "/gravity", "unknown state feature"},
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
  EXPECT_EQ(Detail(status, "line"),
            std::to_string(1 + std::count(text.begin(), text.begin() + at, '\n')));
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
  Result<Schema> schema =
      LoadSchemaFile(std::string(BBLIB_SOURCE_DIR) + "/data/hexapod.schema.json");
  ASSERT_TRUE(schema.ok()) << schema.status().ToString();
  EXPECT_EQ(*schema, ReferenceHexapodSchema());
  Status missing = LoadSchemaFile("/nonexistent/x.yml").status();
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
  EXPECT_EQ(Detail(missing, "file"), "/nonexistent/x.yml");
}

}  // namespace
}  // namespace bblib
