// The `bblib` binary on a PostgreSQL library: merging SQLite files into it and exporting it
// give what the same commands give on an SQLite library, byte for byte. Skipped, saying why,
// without a server (PostgresTestUrl()).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "tests/storage/store_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace bblib::testing {
namespace {

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

// Runs `bblib ARGS` (arguments already quoted for the shell) with its output captured.
CliRun Bblib(const LibraryPlace& place, const std::string& args) {
  std::string out = place.File("stdout.txt"), err = place.File("stderr.txt");
  std::string command = std::string(BBLIB_BIN_DIR) + "/bblib " + args + " >" + out + " 2>" + err;
  int raw = std::system(command.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, ReadFile(out), ReadFile(err)};
}

std::string Quoted(const std::string& text) { return "'" + text + "'"; }

TEST(PgCliTest, MergeIntoAndExportFromPostgresEqualTheSqliteResults) {
  if (PostgresTestUrl().empty()) {
    GTEST_SKIP() << "no PostgreSQL server for tests: set BBLIB_TEST_PG_URL or PGHOST "
                    "(./scripts/test runs the suite inside pg_virtualenv)";
  }
  LibraryPlace files(Backend::kSqlite);
  LibraryPlace databases(Backend::kPostgres);
  // a.db; b.db holds a copy of a's content plus experiences of its own.
  std::string a = files.Location("a.db"), b = files.Location("b.db");
  {
    auto store_a = MustOpen(a);
    Populate(*store_a);
    ASSERT_TRUE(store_a->RecordExperiences("hexapod", RandomExperiences(31, 60, "e", "op1")).ok());
    auto store_b = MustOpen(b);
    auto content = store_a->Read("");
    ASSERT_TRUE(content.ok());
    ASSERT_TRUE(store_b->Apply(*content).ok());
    ASSERT_TRUE(store_b->RecordExperiences("hexapod", RandomExperiences(32, 40, "f", "op2")).ok());
  }
  std::string pg = databases.Location("merged");
  CliRun merged = Bblib(files, "merge --into " + Quoted(pg) + " " + a + " " + b);
  ASSERT_EQ(merged.code, 0) << merged.err;
  EXPECT_NE(merged.out.find("60 contributions were already in"), std::string::npos)
      << merged.out;
  EXPECT_EQ(merged.out.find("secret"), std::string::npos);
  // Merging again counts nothing twice, in one transaction.
  CliRun again = Bblib(files, "merge --into " + Quoted(pg) + " " + a + " " + b);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("160 contributions were already in"), std::string::npos)
      << again.out;

  std::string sqlite = files.Location("merged.db");
  CliRun reference = Bblib(files, "merge --into " + sqlite + " " + a + " " + b);
  ASSERT_EQ(reference.code, 0) << reference.err;
  for (const char* format : {"json", "paper"}) {
    std::string from_pg = files.File(std::string("pg.") + format);
    std::string from_sqlite = files.File(std::string("sqlite.") + format);
    CliRun exported = Bblib(files, "export --db " + Quoted(pg) + " --format " + format +
                                       " --out " + from_pg);
    ASSERT_EQ(exported.code, 0) << exported.err;
    CliRun expected = Bblib(files, "export --db " + sqlite + " --format " + format + " --out " +
                                       from_sqlite);
    ASSERT_EQ(expected.code, 0) << expected.err;
    EXPECT_EQ(ReadFile(from_pg), ReadFile(from_sqlite)) << format;
    EXPECT_GT(ReadFile(from_pg).size(), 1000u) << format;
  }
  // The API agrees as well (experiences keep their origins through both merges).
  auto pg_store = MustOpen(pg);
  auto sqlite_store = MustOpen(sqlite);
  EXPECT_EQ(Dump(*pg_store), Dump(*sqlite_store));
  EXPECT_EQ(pg_store->Count("hexapod")->experiences, 100);

  // An unknown input changes nothing.
  CliRun refused = Bblib(files, "merge --into " + Quoted(pg) + " " + files.File("nope.db"));
  EXPECT_EQ(refused.code, 1);
  EXPECT_NE(refused.err.find("nope.db does not exist"), std::string::npos) << refused.err;
  EXPECT_EQ(Dump(*pg_store), Dump(*sqlite_store));
}

}  // namespace
}  // namespace bblib::testing
