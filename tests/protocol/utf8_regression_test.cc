// Inputs the fuzzers found (tests/fuzz/regressions/), kept in the ordinary test suite too.
#include <gtest/gtest.h>

#include "protocol/bagel_yaml.h"
#include "protocol/library_document.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

std::string Regression(const std::string& path) {
  return testing::ReadFile(std::string(BBLIB_SOURCE_DIR) + "/tests/fuzz/regressions/" + path);
}

TEST(FuzzRegressionTest, MalformedUtf8YamlIsRefusedInsteadOfHanging) {
  auto decoded =
      DecodeLibraryDocument(Regression("fuzz_library_document/yaml_loadall_hang.yml"), "body");
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(decoded.status().message().find("UTF-8"), std::string::npos)
      << decoded.status().ToString();
  EXPECT_EQ(decoded.status().details().at("line"), "1");
}

TEST(FuzzRegressionTest, YamlOnWhichTheParserStopsAdvancingIsRefusedInsteadOfHanging) {
  // Valid UTF-8 on which yaml-cpp 0.7's LoadAll reported null documents at one position
  // forever (jbeder/yaml-cpp#1319).
  auto decoded = DecodeLibraryDocument(
      Regression("fuzz_library_document/yaml_parser_no_progress.yml"), "body");
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(decoded.status().message().find("cannot continue"), std::string::npos)
      << decoded.status().ToString();
  EXPECT_EQ(decoded.status().details().at("line"), "2");
}

TEST(FuzzRegressionTest, NonUtf8NodeNamesAreRefused) {
  auto graph = ParseBagelGraph(Regression("fuzz_bagel_yaml/emit_roundtrip_differs.yml"), "g.yml");
  ASSERT_FALSE(graph.ok());
  EXPECT_NE(graph.status().message().find("UTF-8"), std::string::npos)
      << graph.status().ToString();
}

TEST(FuzzRegressionTest, NonUtf8OutputPortNamesAreRefused) {
  auto graph = ParseBagelGraph(Regression("fuzz_bagel_yaml/non_utf8_output_port.yml"), "g.yml");
  ASSERT_FALSE(graph.ok());
  EXPECT_NE(graph.status().message().find("UTF-8"), std::string::npos)
      << graph.status().ToString();
  EXPECT_EQ(graph.status().details().at("field"), "/nodes/0/outputs/0");
}

}  // namespace
}  // namespace bblib
