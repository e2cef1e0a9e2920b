// End-to-end tests of the `bblib` binary on real library files: exit codes, messages on stderr,
// and that a refused command changes nothing. The tests of `bblib serve` as a running process
// are in serve_process_test.cc.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "storage/store.h"
#include "tests/cli/cli_fixture.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

using testing::Bblib;
using testing::CliRun;
using testing::ReadFile;
using testing::TempDir;
using testing::WriteFile;

// The paper's example (SPEC section 2) with a given mean velocity and operator.
void WritePaperExample(const TempDir& dir, const std::string& name, double velocity,
                       const std::string& config = "planar_rigid_test3") {
  WriteFile(dir.File("planar_rigid_noSlope.yml"),
            "step hazard: 0.0\nslope x: 0\nslope y: 0\nroughness: 0.1\n");
  WriteFile(dir.File("topology_0.yml"), ReadFile(std::string(BBLIB_TEST_DATA_DIR) +
                                                 "/bagel/gui_test_graph.yml"));
  WriteFile(dir.File(name),
            "name: planar_rigid_pattern3\n"
            "type: parameter behavior\n"
            "parameters:\n"
            "  walking_speed: {SpeedX: 50, LengthFactor: 0.51, LiftTime: 200, ShiftTime: 1400,\n"
            "                  TouchdownTime: 200, PhaseShift: 0.0}\n"
            "  posture: {BodyHeight: 0.26, BodyShiftX: 0.1, BodyLean: 10.0, LegWidth: 0.42}\n"
            "---\n"
            "name: " + config + "\n"
            "topology: topology_0.yml\n"
            "merge type: wta\n"
            "behaviors:\n"
            "  planar_rigid_pattern3: 1\n"
            "context evaluations:\n"
            "  - setup: real\n"
            "    evaluations: 53\n"
            "    state: planar_rigid_noSlope.yml\n"
            "    performance:\n"
            "      velocity x: [" + std::to_string(velocity) + ", 3, mm/s]\n"
            "      velocity y: [5, 1, mm/s]\n"
            "      turn rate: [0, 0, \xc2\xb0/s]\n"
            "      body height: [250, 0, mm]\n"
            "      body width: [890, 0, mm]\n"
            "      ssm: [145, 0, mm]\n"
            "      epd: [0.73, 0.1, Wh/m]\n"
            "      power consumption: [119, 7, W]\n");
}

Counts CountsOf(const std::string& db) {
  OpenOptions options;
  options.read_only = true;
  options.create = false;
  auto store = OpenStore(db, options);
  EXPECT_TRUE(store.ok()) << store.status().ToString();
  auto counts = (*store)->Count("hexapod");
  EXPECT_TRUE(counts.ok()) << counts.status().ToString();
  return *counts;
}

TEST(CliTest, InitImportStatsExport) {
  TempDir dir;
  std::string db = dir.File("lib.db");
  CliRun init = Bblib(dir, "init --db " + db);
  ASSERT_EQ(init.code, 0) << init.err;
  WritePaperExample(dir, "paper.yml", 45);
  CliRun import = Bblib(dir, "import --db " + db + " " + dir.File("paper.yml"));
  ASSERT_EQ(import.code, 0) << import.err;
  Counts counts = CountsOf(db);
  EXPECT_EQ(counts.behaviors, 2);  // the pattern and the topology graph
  EXPECT_EQ(counts.configurations, 1);
  EXPECT_EQ(counts.evaluations, 1);
  EXPECT_EQ(counts.aggregates, 1);
  // Importing the same file again counts nothing twice.
  ASSERT_EQ(Bblib(dir, "import --db " + db + " " + dir.File("paper.yml")).code, 0);
  EXPECT_EQ(CountsOf(db).aggregates, 1);
  CliRun stats = Bblib(dir, "stats --db " + db);
  ASSERT_EQ(stats.code, 0) << stats.err;
  EXPECT_NE(stats.out.find("velocity_x"), std::string::npos);
  EXPECT_NE(stats.out.find("53"), std::string::npos);
  CliRun stats_json = Bblib(dir, "stats --json --db " + db);
  ASSERT_EQ(stats_json.code, 0) << stats_json.err;
  EXPECT_NE(stats_json.out.find("\"evaluations\": 1"), std::string::npos);
  // Exports are deterministic: twice the same bytes, in every format.
  for (std::string format : {"json", "yaml", "paper"}) {
    CliRun a = Bblib(dir, "export --db " + db + " --format " + format);
    CliRun b = Bblib(dir, "export --db " + db + " --format " + format);
    ASSERT_EQ(a.code, 0) << a.err;
    EXPECT_EQ(a.out, b.out) << format;
    EXPECT_FALSE(a.out.empty());
  }
}

TEST(CliTest, ExportImportRoundTripGivesTheSameExport) {
  TempDir dir;
  std::string db = dir.File("a.db"), copy = dir.File("b.db");
  ASSERT_EQ(Bblib(dir, "init --db " + db).code, 0);
  WritePaperExample(dir, "paper.yml", 45);
  ASSERT_EQ(Bblib(dir, "import --db " + db + " " + dir.File("paper.yml")).code, 0);
  for (std::string format : {"json", "yaml"}) {
    std::string file = dir.File("export." + format);
    ASSERT_EQ(Bblib(dir, "export --db " + db + " --format " + format + " --out " + file).code, 0);
    std::string target = dir.File("copy-" + format + ".db");
    CliRun init = Bblib(dir, "init --db " + target);
    ASSERT_EQ(init.code, 0) << init.err;
    CliRun import = Bblib(dir, "import --db " + target + " " + file);
    ASSERT_EQ(import.code, 0) << import.err;
    CliRun again = Bblib(dir, "export --db " + target + " --format " + format);
    EXPECT_EQ(again.out, ReadFile(file)) << format;
  }
  (void)copy;
}

TEST(CliTest, MergeIsExactAndIdempotent) {
  TempDir dir;
  std::string a = dir.File("a.db"), b = dir.File("b.db"), out = dir.File("out.db");
  ASSERT_EQ(Bblib(dir, "init --db " + a).code, 0);
  ASSERT_EQ(Bblib(dir, "init --db " + b).code, 0);
  WritePaperExample(dir, "a.yml", 40);
  WritePaperExample(dir, "b.yml", 50);
  ASSERT_EQ(Bblib(dir, "import --db " + a + " " + dir.File("a.yml")).code, 0);
  ASSERT_EQ(Bblib(dir, "import --db " + b + " " + dir.File("b.yml")).code, 0);
  CliRun merge = Bblib(dir, "merge --into " + out + " " + a + " " + b);
  ASSERT_EQ(merge.code, 0) << merge.err;
  EXPECT_NE(merge.out.find("(merged)"), std::string::npos);
  Counts counts = CountsOf(out);
  EXPECT_EQ(counts.behaviors, 2);       // same pattern and topology in both
  EXPECT_EQ(counts.configurations, 1);
  EXPECT_EQ(counts.evaluations, 1);     // same configuration, context and setup: pooled
  EXPECT_EQ(counts.aggregates, 2);
  // Merging the same inputs again counts nothing twice.
  ASSERT_EQ(Bblib(dir, "merge --into " + out + " " + a + " " + b).code, 0);
  EXPECT_EQ(CountsOf(out).aggregates, 2);
  OpenOptions options;
  options.read_only = true;
  options.create = false;
  auto store = OpenStore(out, options);
  ASSERT_TRUE(store.ok());
  auto evals = (*store)->ListEvaluations("hexapod", {});
  ASSERT_TRUE(evals.ok());
  ASSERT_EQ(evals->size(), 1u);
  const auto& e = (*evals)[0];
  EXPECT_EQ(e.stats.n, 106);
  EXPECT_NEAR(e.stats.features[0].mean, 45, 1e-12);
  // Chan: m2 = 9*53 + 9*53 + (50-40)^2 * 53*53/106.
  EXPECT_NEAR(e.stats.features[0].m2, 954 + 100 * 53.0 * 53 / 106, 1e-9);
}

TEST(CliTest, RefusedMergeLeavesNoNewOutput) {
  TempDir dir;
  std::string a = dir.File("a.db"), quad = dir.File("quad.db"), out = dir.File("out.db");
  ASSERT_EQ(Bblib(dir, "init --db " + a).code, 0);
  // A second library whose hexapod case base has another schema (one more state feature).
  ASSERT_EQ(Bblib(dir, "init --db " + quad).code, 0);
  ASSERT_EQ(Bblib(dir, "schema add-feature --db " + quad +
                           " --role state --name grip --unit 1 --min 0 --max 1 --step 0.5")
                .code,
            0);
  CliRun merge = Bblib(dir, "merge --into " + out + " " + a + " " + quad);
  EXPECT_EQ(merge.code, 1);
  EXPECT_NE(merge.err.find("grip"), std::string::npos) << merge.err;  // names the difference
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out + ".merging"));
  // Into an existing library the refused merge changes nothing.
  ASSERT_EQ(Bblib(dir, "merge --into " + out + " " + a).code, 0);
  Counts before = CountsOf(out);
  EXPECT_EQ(Bblib(dir, "merge --into " + out + " " + quad).code, 1);
  Counts after = CountsOf(out);
  EXPECT_EQ(before.behaviors, after.behaviors);
  EXPECT_EQ(before.contexts, after.contexts);
}

TEST(CliTest, CorruptAndForeignInputsAreRefusedByName) {
  TempDir dir;
  std::string out = dir.File("out.db"), bad = dir.File("bad.db");
  WriteFile(bad, std::string(8192, 'x'));
  CliRun merge = Bblib(dir, "merge --into " + out + " " + bad);
  EXPECT_EQ(merge.code, 1);
  EXPECT_NE(merge.err.find("bad.db"), std::string::npos) << merge.err;
  EXPECT_EQ(ReadFile(bad), std::string(8192, 'x'));
  CliRun stats = Bblib(dir, "stats --db " + bad);
  EXPECT_EQ(stats.code, 1);
  EXPECT_NE(stats.err.find("bad.db"), std::string::npos) << stats.err;
}

TEST(CliTest, BadImportChangesNothing) {
  TempDir dir;
  std::string db = dir.File("lib.db");
  ASSERT_EQ(Bblib(dir, "init --db " + db).code, 0);
  WritePaperExample(dir, "good.yml", 45);
  std::string text = ReadFile(dir.File("good.yml"));
  std::string unknown = text;
  unknown.replace(unknown.find("velocity y"), 10, "velocity z");
  WriteFile(dir.File("unknown.yml"), unknown);
  CliRun run = Bblib(dir, "import --db " + db + " " + dir.File("good.yml") + " " +
                           dir.File("unknown.yml"));
  EXPECT_EQ(run.code, 1);
  EXPECT_NE(run.err.find("velocity z"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("unknown.yml"), std::string::npos) << run.err;
  EXPECT_EQ(CountsOf(db).behaviors, 0);  // the good file was not imported either
  std::string missing = text;
  missing.replace(missing.find("planar_rigid_noSlope.yml"), 24, "nowhere.yml");
  WriteFile(dir.File("missing.yml"), missing);
  CliRun run2 = Bblib(dir, "import --db " + db + " " + dir.File("missing.yml"));
  EXPECT_EQ(run2.code, 1);
  EXPECT_NE(run2.err.find("nowhere.yml"), std::string::npos) << run2.err;
}

TEST(CliTest, ForgetRemovesASource) {
  TempDir dir;
  std::string db = dir.File("lib.db");
  ASSERT_EQ(Bblib(dir, "init --db " + db).code, 0);
  WritePaperExample(dir, "a.yml", 40);
  WritePaperExample(dir, "b.yml", 50);
  ASSERT_EQ(Bblib(dir, "import --db " + db + " --source op1 " + dir.File("a.yml")).code, 0);
  ASSERT_EQ(Bblib(dir, "import --db " + db + " --source op2 " + dir.File("b.yml")).code, 0);
  CliRun forget = Bblib(dir, "forget --db " + db + " --source op1");
  ASSERT_EQ(forget.code, 0) << forget.err;
  Counts counts = CountsOf(db);
  EXPECT_EQ(counts.aggregates, 1);
  EXPECT_EQ(counts.evaluations, 1);
}

TEST(CliTest, WritesAreRefusedWhileTheLibraryIsHeld) {
  TempDir dir;
  std::string db = dir.File("lib.db");
  ASSERT_EQ(Bblib(dir, "init --db " + db).code, 0);
  OpenOptions options;
  options.hold_writer_lock = true;
  auto holder = OpenStore(db, options);  // stands in for a running server
  ASSERT_TRUE(holder.ok()) << holder.status().ToString();
  WritePaperExample(dir, "a.yml", 40);
  CliRun run = Bblib(dir, "import --db " + db + " " + dir.File("a.yml"));
  EXPECT_EQ(run.code, 1);
  EXPECT_NE(run.err.find("--server"), std::string::npos) << run.err;
  // Reading and backing up still work.
  EXPECT_EQ(Bblib(dir, "stats --db " + db).code, 0);
  CliRun backup = Bblib(dir, "backup --db " + db + " --out " + dir.File("copy.db"));
  EXPECT_EQ(backup.code, 0) << backup.err;
}

TEST(CliTest, SchemaAddFeatureAndUsageErrors) {
  TempDir dir;
  std::string db = dir.File("lib.db");
  ASSERT_EQ(Bblib(dir, "init --db " + db).code, 0);
  CliRun add = Bblib(dir, "schema add-feature --db " + db +
                           " --role state --name ground_hardness --unit 1 --min 0 --max 1 --step 0.25");
  ASSERT_EQ(add.code, 0) << add.err;
  CliRun again = Bblib(dir, "schema add-feature --db " + db +
                             " --role state --name ground_hardness --unit 1 --min 0 --max 1 --step 0.25");
  EXPECT_EQ(again.code, 1);
  CliRun bad_range = Bblib(dir, "schema add-feature --db " + db +
                                 " --role performance --name grip --unit 1 --min 2 --max 1");
  EXPECT_EQ(bad_range.code, 1);
  EXPECT_NE(bad_range.err.find("less than max"), std::string::npos) << bad_range.err;
  EXPECT_NE(Bblib(dir, "frobnicate").code, 0);
  EXPECT_EQ(Bblib(dir, "merge --help").code, 0);
}

}  // namespace
}  // namespace bblib
