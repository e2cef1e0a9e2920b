// The paper's YAML export (bblib export --format paper): its form, determinism and re-import.
#include "protocol/paper_export.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "protocol/import.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

// The evaluations a store would pool from the imported aggregates (one aggregate each here).
std::vector<EvaluationRecord> EvaluationsOf(const CaseBaseContent& content) {
  std::vector<EvaluationRecord> out;
  for (const auto& a : content.aggregates) {
    EvaluationRecord e;
    e.configuration = a.configuration;
    e.setup = a.setup;
    e.context = a.context;
    e.stats = a.stats;
    out.push_back(e);
  }
  return out;
}

CaseBaseContent ImportExamples() {
  std::string dir = std::string(BBLIB_SOURCE_DIR) + "/data/examples";
  Result<LibraryContent> result = ImportFiles(
      {dir + "/paper_example.yml", dir + "/walking_patterns.yml"}, ReferenceHexapodSchema(), {});
  EXPECT_TRUE(result.ok()) << result.status().ToString();
  return result.ok() ? result->casebases[0] : CaseBaseContent{};
}

TEST(PaperExportTest, WritesThePaperForm) {
  Result<LibraryContent> result =
      ImportFiles({std::string(BBLIB_TEST_DATA_DIR) + "/paper/paper_example.yml"},
                  ReferenceHexapodSchema(), {});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  const CaseBaseContent& content = result->casebases[0];
  std::string text = EncodePaperYaml(content, EvaluationsOf(content));
  for (const char* line :
       {"name: planar_pattern\ntype: parameter behavior\nparameters:\n  posture:\n"
        "    BodyHeight: 0.26\n",
        "    SpeedX: 50\n",
        "---\nname: planar_rigid_test3\ntopology: topology_0\nmerge type: wta\n"
        "behaviors:\n  planar_rigid_pattern3: 1\ncontext evaluations:\n  - setup: real\n"
        "    evaluations: 53\n    state:\n      step hazard: 0\n      slope x: 0\n"
        "      slope y: 0\n      roughness: 0.1\n    performance:\n"
        "      velocity x: [45, 3, mm/s]\n",
        "      epd: [0.73, 0.1, Wh/m]\n", "      power: [119, 7, W]\n",
        "      turn rate: [0, 0, deg/s]\n"}) {
    EXPECT_NE(text.find(line), std::string::npos) << line << "\nin:\n" << text;
  }
  EXPECT_EQ(text.find("topology_0\n---"), std::string::npos);  // graph behaviors are not written
  EXPECT_EQ(text.find("dsa"), std::string::npos);
}

TEST(PaperExportTest, IsDeterministicAndImportsBack) {
  CaseBaseContent content = ImportExamples();
  std::vector<EvaluationRecord> evaluations = EvaluationsOf(content);
  std::string text = EncodePaperYaml(content, evaluations);
  std::reverse(evaluations.begin(), evaluations.end());
  CaseBaseContent reversed = content;
  std::reverse(reversed.behaviors.begin(), reversed.behaviors.end());
  std::reverse(reversed.configurations.begin(), reversed.configurations.end());
  EXPECT_EQ(EncodePaperYaml(reversed, evaluations), text);
  EXPECT_NE(text.find("failures: 4\n"), std::string::npos);
  EXPECT_NE(text.find("power: [135, 5, W, 8]\n"), std::string::npos) << text;

  // The export names topologies by behavior name, so it imports as a text with no files.
  Result<LibraryContent> back = ImportText(text, "export.yml", content.schema, {});
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  const CaseBaseContent& again = back->casebases[0];
  EXPECT_EQ(again.behaviors.size(), content.behaviors.size() - 1);  // no graph behavior
  EXPECT_EQ(again.configurations.size(), content.configurations.size());
  ASSERT_EQ(again.aggregates.size(), content.aggregates.size());
  // Each evaluation comes back with the same counts, context and (to rounding) statistics.
  std::vector<EvaluationRecord> original = EvaluationsOf(content);
  for (const auto& e : EvaluationsOf(again)) {
    auto match = std::find_if(original.begin(), original.end(), [&](const EvaluationRecord& o) {
      return o.configuration == e.configuration && o.setup == e.setup && o.context == e.context;
    });
    ASSERT_NE(match, original.end()) << e.configuration;
    EXPECT_EQ(match->stats.n, e.stats.n);
    EXPECT_EQ(match->stats.failures, e.stats.failures);
    for (std::size_t i = 0; i < e.stats.features.size(); ++i) {
      const FeatureStats& p = match->stats.features[i];
      const FeatureStats& q = e.stats.features[i];
      EXPECT_EQ(p.count, q.count);
      EXPECT_DOUBLE_EQ(p.mean, q.mean);
      EXPECT_NEAR(p.m2, q.m2, 1e-9 * (1 + p.m2));
      EXPECT_DOUBLE_EQ(p.cycle_mean, q.cycle_mean);
    }
  }
}

}  // namespace
}  // namespace bblib
