// Declared graph ranges (protocol/graph_ranges.h): parsed from a Bagel file's `ranges:` key,
// carried as the companion parameter behavior `NAME#ranges`, checked on import (files, library
// documents) with the documented refusal rule, and kept by a real SQLite store across a reopen.
#include "protocol/graph_ranges.h"

#include <gtest/gtest.h>

#include "protocol/import.h"
#include "protocol/library_document.h"
#include "storage/store.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

using testing::TempDir;

std::string Fixture(const std::string& name) {
  return testing::ReadFile(std::string(BBLIB_TEST_DATA_DIR) + "/bagel/" + name);
}

// The fixture with a `ranges:` key appended.
std::string WriteWithRanges(const TempDir& dir, const std::string& fixture,
                            const std::string& file, const std::string& ranges) {
  std::string path = dir.File(file);
  testing::WriteFile(path, Fixture(fixture) + "\nranges: " + ranges + "\n");
  return path;
}

const Behavior* Find(const LibraryContent& content, const std::string& name) {
  for (const auto& b : content.casebases.front().behaviors) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

std::string Detail(const Status& s, const std::string& key) {
  auto it = s.details().find(key);
  return it == s.details().end() ? "" : it->second;
}

TEST(DeclaredRangesTest, ImportKeepsRangesAsCompanionWhenNoPoleIsInRange) {
  TempDir dir;
  std::string path = WriteWithRanges(dir, "nanTest.yml", "nan_ok.yml", "{inputs: {INPUT1: [0, 1]}}");
  auto content = ImportFiles({path}, ReferenceHexapodSchema(), {});
  ASSERT_TRUE(content.ok()) << content.status().ToString();
  ASSERT_NE(Find(*content, "nan_ok"), nullptr);
  const Behavior* companion = Find(*content, "nan_ok#ranges");
  ASSERT_NE(companion, nullptr);
  EXPECT_EQ(companion->parameters, (ParameterMap{{"inputs.INPUT1.hi", 1}, {"inputs.INPUT1.lo", 0}}));
  auto ranges = RangesFromBehavior(*companion);
  ASSERT_TRUE(ranges.ok());
  EXPECT_EQ(ranges->inputs.at("INPUT1"), Interval::Of(0, 1));
}

TEST(DeclaredRangesTest, ImportRefusesAPossibleSingularityNamingTheNode) {
  TempDir dir;
  std::string path = WriteWithRanges(dir, "nanTest.yml", "nan_bad.yml", "{inputs: {INPUT1: [0, 2]}}");
  auto content = ImportFiles({path}, ReferenceHexapodSchema(), {});
  ASSERT_FALSE(content.ok());
  EXPECT_EQ(content.status().code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Detail(content.status(), "behavior"), "nan_bad");
  EXPECT_EQ(Detail(content.status(), "node"), "DIVIDE2");
  EXPECT_EQ(Detail(content.status(), "kind"), "division_by_zero");
  EXPECT_EQ(Detail(content.status(), "file"), path);
  // nan2Test: a pole at y = 0.5 only when the declared range of y holds it.
  std::string ok2 = WriteWithRanges(dir, "nan2Test.yml", "nan2_ok.yml",
                                    "{inputs: {INPUT1: [0, 1], INPUT2: [0.6, 1]}}");
  EXPECT_TRUE(ImportFiles({ok2}, ReferenceHexapodSchema(), {}).ok());
  std::string bad2 = WriteWithRanges(dir, "nan2Test.yml", "nan2_bad.yml",
                                     "{inputs: {INPUT1: [0, 1], INPUT2: [0, 1]}}");
  EXPECT_FALSE(ImportFiles({bad2}, ReferenceHexapodSchema(), {}).ok());
}

TEST(DeclaredRangesTest, OutputRangesBoundTheComputedRange) {
  TempDir dir;
  // acos on [-1, 1] lies in [0, pi]: a declared [0, 3] is too narrow, [0, 3.2] holds it.
  std::string narrow = WriteWithRanges(dir, "acosTest.yml", "acos_narrow.yml",
                                       "{inputs: {INPUT1: [-1, 1]}, outputs: {OUTPUT3: [0, 3]}}");
  auto refused = ImportFiles({narrow}, ReferenceHexapodSchema(), {});
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(Detail(refused.status(), "output"), "OUTPUT3");
  std::string wide = WriteWithRanges(dir, "acosTest.yml", "acos_wide.yml",
                                     "{inputs: {INPUT1: [-1, 1]}, outputs: {OUTPUT3: [0, 3.2]}}");
  EXPECT_TRUE(ImportFiles({wide}, ReferenceHexapodSchema(), {}).ok());
  std::string unknown = WriteWithRanges(dir, "acosTest.yml", "acos_unknown.yml",
                                        "{inputs: {INPUT1: [-1, 1]}, outputs: {NOPE: [0, 4]}}");
  EXPECT_FALSE(ImportFiles({unknown}, ReferenceHexapodSchema(), {}).ok());
  std::string unknown_in = WriteWithRanges(dir, "acosTest.yml", "acos_unknown_in.yml",
                                           "{inputs: {NOPE: [-1, 1]}}");
  EXPECT_FALSE(ImportFiles({unknown_in}, ReferenceHexapodSchema(), {}).ok());
}

TEST(DeclaredRangesTest, MalformedRangesNameFieldAndLine) {
  TempDir dir;
  std::string reversed = WriteWithRanges(dir, "nanTest.yml", "rev.yml", "{inputs: {INPUT1: [1, 0]}}");
  auto r = ImportFiles({reversed}, ReferenceHexapodSchema(), {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(Detail(r.status(), "field"), "/ranges/inputs/INPUT1");
  EXPECT_NE(Detail(r.status(), "line"), "");
  std::string text = WriteWithRanges(dir, "nanTest.yml", "txt.yml", "{inputs: {INPUT1: [a, 1]}}");
  auto t = ImportFiles({text}, ReferenceHexapodSchema(), {});
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code(), StatusCode::kInvalidArgument);
  // An infinite end is allowed and leaves the pole in range: refused.
  std::string open = WriteWithRanges(dir, "nanTest.yml", "open.yml", "{inputs: {INPUT1: [0, .inf]}}");
  EXPECT_FALSE(ImportFiles({open}, ReferenceHexapodSchema(), {}).ok());
}

TEST(DeclaredRangesTest, LibraryDocumentsAreCheckedAndStoredRangesSurviveAReopen) {
  TempDir dir;
  std::string path = WriteWithRanges(dir, "nanTest.yml", "nan_ok.yml", "{inputs: {INPUT1: [0, 1]}}");
  auto content = ImportFiles({path}, ReferenceHexapodSchema(), {});
  ASSERT_TRUE(content.ok());
  std::string doc = EncodeLibraryDocument(*content, DocumentFormat::kJson);
  EXPECT_TRUE(DecodeLibraryDocument(doc, "doc.json").ok());
  // The same document with the companion's upper end moved over the pole at 1.5 is refused.
  std::string tampered = doc;
  std::size_t at = tampered.find("\"hi\": 1");
  ASSERT_NE(at, std::string::npos) << doc;
  tampered.replace(at, 7, "\"hi\": 2");
  auto refused = DecodeLibraryDocument(tampered, "doc.json");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(Detail(refused.status(), "node"), "DIVIDE2");

  std::string db = dir.File("lib.sqlite");
  {
    auto store = OpenStore(db, {});
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    ASSERT_TRUE((*store)->CreateCaseBase(ReferenceHexapodSchema()).ok());
    ASSERT_TRUE((*store)->Apply(*content).ok());
  }
  auto store = OpenStore(db, {});
  ASSERT_TRUE(store.ok());
  auto companion = (*store)->GetBehavior("hexapod", "nan_ok#ranges");
  ASSERT_TRUE(companion.ok()) << companion.status().ToString();
  auto ranges = RangesFromBehavior(*companion);
  ASSERT_TRUE(ranges.ok());
  EXPECT_EQ(ranges->inputs.at("INPUT1"), Interval::Of(0, 1));
  auto read = (*store)->Read("hexapod");
  ASSERT_TRUE(read.ok());
  EXPECT_TRUE(CheckDeclaredRanges(read->casebases.front(), "lib.sqlite").ok());
}

TEST(DeclaredRangesTest, RangesFromAnotherFileOfTheImportAreCheckedToo) {
  TempDir dir;
  std::string graph = dir.File("nan.yml");
  testing::WriteFile(graph, Fixture("nanTest.yml"));
  auto write_ranges = [&](double hi) {
    DeclaredRanges ranges;
    ranges.inputs["INPUT1"] = Interval::Of(0, hi);
    LibraryContent doc;
    CaseBaseContent casebase;
    casebase.schema = ReferenceHexapodSchema();
    casebase.behaviors.push_back(RangesBehavior("nan", ranges).value());
    doc.casebases.push_back(casebase);
    std::string path = dir.File("ranges" + std::to_string(static_cast<int>(hi)) + ".json");
    testing::WriteFile(path, EncodeLibraryDocument(doc, DocumentFormat::kJson));
    return path;
  };
  std::string over_pole = write_ranges(2);
  auto refused = ImportFiles({graph, over_pole}, ReferenceHexapodSchema(), {});
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(Detail(refused.status(), "node"), "DIVIDE2");
  EXPECT_EQ(Detail(refused.status(), "file"), graph + ", " + over_pole);
  EXPECT_TRUE(ImportFiles({graph, write_ranges(1)}, ReferenceHexapodSchema(), {}).ok());
}

TEST(DeclaredRangesTest, CompanionPathsOutsideTheSchemeAreRefused) {
  Behavior b;
  b.name = "g#ranges";
  b.parameters = {{"inputs.x.mid", 1}};
  EXPECT_FALSE(RangesFromBehavior(b).ok());
  b.parameters = {{"inputs.x.lo", 2}, {"inputs.x.hi", 1}};
  EXPECT_FALSE(RangesFromBehavior(b).ok());
  DeclaredRanges none;
  none.inputs["x"] = Interval::Entire();
  EXPECT_FALSE(RangesBehavior("g", none).ok());
}

}  // namespace
}  // namespace bblib
