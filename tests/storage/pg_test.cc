// PostgreSQL-only store tests: migrations recorded and refused when newer, foreign schemas,
// libraries not created when not asked, the writer row, reconnection after the server killed
// the connection, and concurrent writers on one library. Skipped, saying why, without a server
// (PostgresTestUrl()).
#include <gtest/gtest.h>

#include <pqxx/pqxx>

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>

#include "storage/postgres/pg_migrator.h"
#include "storage/postgres/pg_store.h"
#include "tests/storage/store_fixtures.h"

namespace bblib::testing {
namespace {

class PgTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (PostgresTestUrl().empty()) {
      GTEST_SKIP() << "no PostgreSQL server for tests: set BBLIB_TEST_PG_URL or PGHOST "
                      "(./scripts/test runs the suite inside pg_virtualenv)";
    }
  }
  // Runs SQL on library `name` (its schema first in the search_path) and returns the rows.
  pqxx::result Sql(const std::string& name, const std::string& sql) {
    pqxx::connection connection(place_.Location(name));
    pqxx::work work(connection);
    pqxx::result result = work.exec(sql);
    work.commit();
    return result;
  }
  LibraryPlace place_{Backend::kPostgres};
};

TEST_F(PgTest, MigrationsAreRecordedAndANewerLibraryIsRefused) {
  {
    auto store = MustOpen(place_.Location("lib"));
    ASSERT_NE(store, nullptr);
    EXPECT_EQ(store->schema_version(), pg::LatestSchemaVersion());
    Populate(*store);
  }
  pqxx::result rows = Sql("lib", "SELECT version, name FROM schema_version ORDER BY version");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0][0].as<int>(), 1);
  EXPECT_EQ(rows[0][1].as<std::string>(), "0001_initial.sql");
  Sql("lib", "INSERT INTO schema_version (version, name) VALUES (99, '0099_future.sql')");
  for (bool read_only : {false, true}) {
    OpenOptions options;
    options.read_only = read_only;
    auto store = OpenStore(place_.Location("lib"), options);
    ASSERT_FALSE(store.ok());
    EXPECT_EQ(store.status().code(), StatusCode::kFailedPrecondition);
    EXPECT_NE(store.status().message().find("has schema version 99, newer than this bblib "
                                            "supports (1)"),
              std::string::npos)
        << store.status().message();
  }
  // Refused, and left as it was.
  EXPECT_EQ(Sql("lib", "SELECT count(*) FROM schema_version")[0][0].as<int>(), 2);
  EXPECT_EQ(Sql("lib", "SELECT count(*) FROM behaviors")[0][0].as<int>(), 3);
}

TEST_F(PgTest, StoresOpeningANewLibraryTogetherSetItUpOnce) {
  constexpr int kOpeners = 4;
  std::vector<std::string> uuids(kOpeners), errors(kOpeners);
  std::string location = place_.Location("new");
  std::vector<std::thread> threads;
  for (int i = 0; i < kOpeners; ++i) {
    threads.emplace_back([&, i] {
      auto store = OpenStore(location, {});
      if (store.ok()) {
        uuids[i] = (*store)->uuid();
      } else {
        errors[i] = store.status().ToString();
      }
    });
  }
  for (auto& thread : threads) thread.join();
  for (int i = 0; i < kOpeners; ++i) {
    EXPECT_EQ(errors[i], "") << "opener " << i;
    EXPECT_EQ(uuids[i], uuids[0]);
  }
  EXPECT_EQ(Sql("new", "SELECT count(*) FROM schema_version")[0][0].as<int>(), 1);
  EXPECT_EQ(Sql("new", "SELECT count(*) FROM meta WHERE key = 'uuid'")[0][0].as<int>(), 1);
}

TEST_F(PgTest, ASchemaWithForeignTablesIsNotALibrary) {
  Sql("other", "CREATE TABLE meta (key TEXT, value TEXT)");
  auto store = OpenStore(place_.Location("other"), {});
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(store.status().message().find("is not a bblib library"), std::string::npos);
  EXPECT_TRUE(Sql("other", "SELECT to_regclass('casebases') IS NULL")[0][0].as<bool>());
}

TEST_F(PgTest, AMissingLibraryIsNotCreatedWhenNotAsked) {
  OpenOptions no_create;
  no_create.create = false;
  OpenOptions read_only;
  read_only.read_only = true;
  for (const OpenOptions& options : {no_create, read_only}) {
    auto store = OpenStore(place_.Location("empty"), options);
    ASSERT_FALSE(store.ok());
    EXPECT_EQ(store.status().code(), StatusCode::kNotFound);
    EXPECT_NE(store.status().message().find("holds no bblib library"), std::string::npos);
  }
  EXPECT_TRUE(Sql("empty", "SELECT to_regclass('meta') IS NULL")[0][0].as<bool>());
  // A search_path without an existing schema is named as such.
  auto nowhere = OpenStore(PostgresTestUrl() + (PostgresTestUrl().find('?') == std::string::npos
                                                    ? "?"
                                                    : "&") +
                               "options=-csearch_path%3Dbblib_no_such_schema",
                           {});
  ASSERT_FALSE(nowhere.ok());
  EXPECT_EQ(nowhere.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(nowhere.status().message().find("no existing schema"), std::string::npos);
}

TEST_F(PgTest, ReadOnlyStoresRefuseWrites) {
  { Populate(*MustOpen(place_.Location("lib"))); }
  OpenOptions options;
  options.read_only = true;
  auto store = MustOpen(place_.Location("lib"), options);
  ASSERT_NE(store, nullptr);
  auto refused = store->RecordExperiences("hexapod", RandomExperiences(1, 1, "e", "op1"));
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(store->Count("hexapod")->configurations, 3);
}

TEST_F(PgTest, TheWriterRowCountsCommittedWrites) {
  auto store = MustOpen(place_.Location("lib"));
  ASSERT_NE(store, nullptr);
  auto* pg_store = dynamic_cast<PgStore*>(store.get());
  ASSERT_NE(pg_store, nullptr);
  auto before = pg_store->ChangeCounter();
  ASSERT_TRUE(before.ok());
  Populate(*store);  // 1 case base + 3 behaviors + 3 configurations
  ASSERT_TRUE(store->Count("").ok());  // reads count nothing
  auto refused = store->PutBehavior("hexapod", ParameterBehavior("b1", 1), NamePolicy::kConflict);
  EXPECT_EQ(refused.status().code(), StatusCode::kConflict);  // rolled back: not counted
  EXPECT_EQ(*pg_store->ChangeCounter(), *before + 7);
}

TEST_F(PgTest, AStoreReconnectsAfterTheServerDroppedItsConnection) {
  std::string name = "bblib_reconnect_" + std::to_string(::getpid());
  std::string url = place_.Location("lib") + "&application_name=" + name;
  auto store = MustOpen(url);
  ASSERT_NE(store, nullptr);
  Populate(*store);
  auto experiences = RandomExperiences(5, 20, "e", "op1");
  ASSERT_TRUE(store->RecordExperiences("hexapod", {experiences.begin(), experiences.begin() + 10})
                  .ok());
  pqxx::result killed = Sql("lib", "SELECT pg_terminate_backend(pid) FROM pg_stat_activity "
                                   "WHERE application_name = '" + name + "'");
  ASSERT_EQ(killed.size(), 1u);
  // The next call finds the connection broken, reopens it and succeeds.
  auto report = store->RecordExperiences("hexapod", experiences);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(report->stored, 10);
  EXPECT_EQ(report->duplicates, 10);
  EXPECT_EQ(store->Count("hexapod")->experiences, 20);
}

TEST_F(PgTest, ConcurrentWritersOnOneLibraryCountEveryExperienceOnce) {
  { Populate(*MustOpen(place_.Location("lib"))); }
  Schema schema = ReferenceHexapodSchema();
  auto experiences = RandomExperiences(21, 300, "e", "op1");
  constexpr int kWriters = 3;
  std::vector<std::int64_t> stored(kWriters, 0), duplicates(kWriters, 0);
  std::vector<std::string> errors(kWriters);
  std::vector<std::thread> threads;
  for (int w = 0; w < kWriters; ++w) {
    threads.emplace_back([&, w] {
      auto opened = OpenStore(place_.Location("lib"), {});
      if (!opened.ok()) {
        errors[w] = opened.status().ToString();
        return;
      }
      // Each writer sends every experience, in its own order, in batches of 25.
      std::vector<Experience> mine = experiences;
      std::mt19937_64 rng(static_cast<std::uint64_t>(100 + w));
      std::shuffle(mine.begin(), mine.end(), rng);
      for (std::size_t i = 0; i < mine.size(); i += 25) {
        std::vector<Experience> batch(mine.begin() + static_cast<std::ptrdiff_t>(i),
                                      mine.begin() + static_cast<std::ptrdiff_t>(i + 25));
        auto report = (*opened)->RecordExperiences("hexapod", batch);
        if (!report.ok()) {
          errors[w] = report.status().ToString();
          return;
        }
        stored[w] += report->stored;
        duplicates[w] += report->duplicates;
      }
    });
  }
  for (auto& thread : threads) thread.join();
  std::int64_t total_stored = 0, total_duplicates = 0;
  for (int w = 0; w < kWriters; ++w) {
    EXPECT_EQ(errors[w], "") << "writer " << w;
    total_stored += stored[w];
    total_duplicates += duplicates[w];
  }
  EXPECT_EQ(total_stored, 300);
  EXPECT_EQ(total_duplicates, 300 * (kWriters - 1));
  auto store = MustOpen(place_.Location("lib"));
  auto reference = TwoPass(schema, experiences);
  auto evaluations = store->ListEvaluations("hexapod", {});
  ASSERT_TRUE(evaluations.ok());
  ASSERT_EQ(evaluations->size(), reference.size());
  for (const auto& record : *evaluations) {
    const ReferenceStats& r = reference[EvaluationKeyOf(schema, record)];
    EXPECT_EQ(record.stats.n, r.n);
    EXPECT_EQ(record.stats.failures, r.failures);
    for (std::size_t i = 0; i < schema.performance.size(); ++i) {
      EXPECT_EQ(record.stats.features[i].count, r.count[i]);
      const FeatureStats& f = record.stats.features[i];
      EXPECT_NEAR(f.mean, r.mean[i], 1e-9 * std::max(1.0, std::fabs(r.mean[i])));
      EXPECT_NEAR(f.m2, r.m2[i], 1e-9 * std::max(1.0, std::fabs(r.m2[i])));
    }
  }
  // The stored statistics are the exact fold of the contributions in id order: forgetting a
  // source nobody has recomputes nothing, and forgetting op1 removes everything.
  auto forget = store->Forget("hexapod", "op1");
  ASSERT_TRUE(forget.ok());
  EXPECT_EQ(forget->experiences_removed, 300);
  EXPECT_EQ(forget->evaluations_removed, static_cast<std::int64_t>(reference.size()));
}

// A busy library (another transaction holds the writer row past the lock timeout): the CLI's
// store names the database and says what PostgreSQL said; a server's store
// (OpenOptions::display_name) says "the library" with a fixed text, so no host, relation or SQL
// reaches a client (docs/answer_text.md). Both still tell their location to logs.
TEST_F(PgTest, ABusyLibraryNamesTheDatabaseOnlyInTheCliStore) {
  { Populate(*MustOpen(place_.Location("lib"))); }
  OpenOptions cli;
  cli.busy_timeout_ms = 200;
  OpenOptions served = cli;
  served.display_name = OpenOptions::kServerDisplayName;
  auto cli_store = MustOpen(place_.Location("lib"), cli);
  auto served_store = MustOpen(place_.Location("lib"), served);
  ASSERT_NE(cli_store, nullptr);
  ASSERT_NE(served_store, nullptr);
  pqxx::connection holder(place_.Location("lib"));
  pqxx::work hold(holder);
  hold.exec("UPDATE writer SET changes = changes WHERE id = 1");
  auto experiences = RandomExperiences(3, 1, "e", "op1");
  auto cli_busy = cli_store->RecordExperiences("hexapod", experiences);
  auto served_busy = served_store->RecordExperiences("hexapod", experiences);
  hold.abort();
  ASSERT_FALSE(cli_busy.ok());
  EXPECT_EQ(cli_busy.status().code(), StatusCode::kUnavailable) << cli_busy.status().ToString();
  EXPECT_EQ(cli_busy.status().message().rfind(cli_store->location() + " is busy: ", 0), 0u)
      << cli_busy.status().message();
  EXPECT_NE(cli_busy.status().message().find("lock timeout"), std::string::npos)
      << cli_busy.status().message();
  ASSERT_FALSE(served_busy.ok());
  EXPECT_EQ(served_busy.status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(served_busy.status().message(), "the library is busy: a lock timed out; try again");
  EXPECT_EQ(served_store->location(), cli_store->location());
  EXPECT_EQ(served_store->Count("hexapod")->experiences, 0);
}

}  // namespace
}  // namespace bblib::testing
