// `bblib serve`'s connections to PostgreSQL: it holds one writer connection and
// --read-connections read connections, no more; connections killed by pg_terminate_backend
// (from a separate admin connection) are replaced on their next use, the requests meanwhile
// succeed or fail with a clean 503 only; a database that is busy (a lock held longer than the
// statement timeout) gives a clean 503 quickly while reads go on; the default statement timeout
// applies only when nothing else set one. Needs a PostgreSQL server (skipped without one).
#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <pqxx/pqxx>
#include <thread>

#include "protocol/json_codec.h"
#include "storage/postgres/pg_failure.h"
#include "tests/storage/pg_serve_process.h"
#include "tests/storage/store_fixtures.h"

namespace bblib::testing {
namespace {

using Clock = std::chrono::steady_clock;

#define BBLIB_NEED_POSTGRES()                                                          \
  if (PostgresTestUrl().empty()) {                                                     \
    GTEST_SKIP() << "no PostgreSQL server for tests: set BBLIB_TEST_PG_URL or PGHOST " \
                    "(./scripts/test runs the suite inside pg_virtualenv)";            \
  }

// Backends of `application` (the server's connections: the URL names the application).
int Backends(pqxx::connection& admin, const std::string& application) {
  pqxx::nontransaction tx(admin);
  return tx
      .exec_params1("SELECT count(*) FROM pg_stat_activity WHERE application_name = $1",
                    application)[0]
      .as<int>();
}

std::string OneExperience(const std::string& id) {
  std::mt19937_64 rng(std::hash<std::string>{}(id));
  Schema schema = ReferenceHexapodSchema();
  return EncodeExperienceJson(RandomExperience(rng, schema, id, "c1", "sim", "pool"), schema);
}

// A library with the test fixtures and a server on it whose connections carry `application`
// (and a statement timeout, through libpq's options, when `statement_timeout_ms` > 0).
struct PooledServer {
  LibraryPlace place{Backend::kPostgres};
  std::string application = "bblib_pool_" + std::to_string(::getpid());
  std::string log = place.File("serve.log");
  std::unique_ptr<ServeProcess> server;

  explicit PooledServer(const std::vector<std::string>& extra, int statement_timeout_ms = 0) {
    std::string location = place.Location("lib");
    auto store = MustOpen(location);
    if (store != nullptr) Populate(*store);
    store.reset();
    std::string url = WithUrlParameter(location, "application_name", application);
    if (statement_timeout_ms > 0) {
      url.replace(url.find("options=") + 8, 0,
                  "-cstatement_timeout%3D" + std::to_string(statement_timeout_ms) + "%20");
    }
    server = std::make_unique<ServeProcess>(url, log, extra);
  }
};

TEST(PgHttpPoolTest, ServerHoldsOneWriterAndNReadersAndReplacesBrokenOnes) {
  BBLIB_NEED_POSTGRES();
  constexpr int kReaders = 3;
  // The writer, the readers, and the follower's connection (it polls the change counter).
  constexpr int kConnections = 1 + kReaders + 1;
  PooledServer pooled({"--threads", "6", "--read-connections", std::to_string(kReaders)});
  ASSERT_GT(pooled.server->port(), 0) << ReadFile(pooled.log);
  pqxx::connection admin(PostgresTestUrl());
  EXPECT_EQ(Backends(admin, pooled.application), kConnections);

  httplib::Client client("127.0.0.1", pooled.server->port());
  ASSERT_EQ(
      client.Post("/v1/casebases/hexapod/experiences", OneExperience("before"), "application/json")
          ->status,
      201);
  ASSERT_EQ(client.Get("/v1/health")->status, 200);

  // Cut every connection of the server, and wait until the server side is gone.
  {
    pqxx::nontransaction tx(admin);
    auto killed = tx.exec_params(
        "SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE application_name = $1",
        pooled.application);
    EXPECT_EQ(killed.size(), static_cast<std::size_t>(kConnections));
  }
  for (int i = 0; i < 100 && Backends(admin, pooled.application) > 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(Backends(admin, pooled.application), 0);

  // Concurrent reads and writes right after: 2xx or a clean 503, nothing else.
  std::mutex mutex;
  std::vector<std::string> problems;
  int unavailable = 0, ok = 0;
  std::vector<std::thread> threads;
  for (int t = 0; t < 6; ++t) {
    threads.emplace_back([&, t] {
      httplib::Client c("127.0.0.1", pooled.server->port());
      for (int i = 0; i < 8; ++i) {
        httplib::Result res =
            i % 2 == 0
                ? c.Post("/v1/casebases/hexapod/experiences",
                         OneExperience("after-" + std::to_string(t) + "-" + std::to_string(i)),
                         "application/json")
                : (i % 4 == 1 ? c.Get("/v1/casebases/hexapod/evaluations") : c.Get("/v1/health"));
        std::lock_guard lock(mutex);
        if (!res) {
          problems.push_back("transport error " + httplib::to_string(res.error()));
        } else if (res->status / 100 == 2) {
          ++ok;
        } else {
          std::string unclean =
              UncleanUnavailable(res->status, res->get_header_value("Retry-After"), res->body);
          if (unclean.empty()) {
            ++unavailable;
          } else {
            problems.push_back(unclean);
          }
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  std::printf("after pg_terminate_backend on all %d connections: %d requests ok, %d clean 503\n",
              kConnections, ok, unavailable);
  for (const auto& p : problems) ADD_FAILURE() << p;
  // Then everything succeeds again, and the pool has not grown.
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(client
                  .Post("/v1/casebases/hexapod/experiences",
                        OneExperience("later-" + std::to_string(i)), "application/json")
                  ->status,
              201);
    EXPECT_EQ(client.Get("/v1/casebases/hexapod/evaluations")->status, 200);
    EXPECT_EQ(client.Get("/v1/health")->status, 200);
  }
  int backends = Backends(admin, pooled.application);
  EXPECT_GE(backends, 2);  // the writer and at least one reader came back
  EXPECT_LE(backends, kConnections);
  EXPECT_EQ(pooled.server->Stop(), 0) << ReadFile(pooled.log);
}

TEST(PgHttpPoolTest, ABusyDatabaseGivesAQuick503WhileReadsGoOn) {
  BBLIB_NEED_POSTGRES();
  // statement_timeout 300 ms from the URL (libpq's options), under the 5 s lock timeout.
  PooledServer pooled({}, 300);
  ServeProcess& server = *pooled.server;
  ASSERT_GT(server.port(), 0) << ReadFile(pooled.log);
  httplib::Client client("127.0.0.1", server.port());
  ASSERT_EQ(
      client.Post("/v1/casebases/hexapod/experiences", OneExperience("free"), "application/json")
          ->status,
      201);

  // Another session holds the writer row: writes wait for it, reads do not.
  pqxx::connection admin(PostgresTestUrl());
  pqxx::work hold(admin);
  hold.exec("SELECT changes FROM " + pooled.place.SchemaOf("lib") +
            ".writer WHERE id = 1 FOR UPDATE");
  auto begin = Clock::now();
  auto busy = client.Post("/v1/casebases/hexapod/experiences", OneExperience("blocked"),
                          "application/json");
  double waited = std::chrono::duration<double>(Clock::now() - begin).count();
  ASSERT_TRUE(busy);
  EXPECT_EQ(UncleanUnavailable(busy->status, busy->get_header_value("Retry-After"), busy->body),
            "");
  EXPECT_NE(busy->body.find("busy"), std::string::npos) << busy->body;
  EXPECT_LT(waited, 2.0) << "the statement timeout did not cut the wait";
  EXPECT_EQ(client.Get("/v1/health")->status, 200);
  EXPECT_EQ(client.Get("/v1/casebases/hexapod/evaluations")->status, 200);
  hold.abort();
  // The same id again once the lock is gone: stored now.
  auto retried = client.Post("/v1/casebases/hexapod/experiences", OneExperience("blocked"),
                             "application/json");
  ASSERT_TRUE(retried);
  EXPECT_EQ(retried->status, 201) << retried->body;
  std::printf("a write behind a held lock answered 503 after %.3f s\n", waited);
  EXPECT_EQ(server.Stop(), 0);
}

TEST(PgHttpPoolTest, TheDefaultStatementTimeoutYieldsToOneTheUrlOrServerSet) {
  BBLIB_NEED_POSTGRES();
  auto timeout_after_setup = [](const std::string& url) {
    pqxx::connection connection(url);
    pqxx::nontransaction tx(connection);
    tx.exec(pg::DefaultStatementTimeoutSql());
    return tx.exec1("SHOW statement_timeout")[0].as<std::string>();
  };
  std::string base = PostgresTestUrl();
  EXPECT_EQ(timeout_after_setup(base), "1min");
  EXPECT_EQ(timeout_after_setup(WithUrlParameter(base, "options", "-cstatement_timeout%3D250")),
            "250ms");
  // The URL's connection parameters win over the defaults, which are added otherwise.
  std::string given = pg::WithConnectionDefaults(base + "?connect_timeout=9", 5);
  EXPECT_NE(given.find("connect_timeout=9"), std::string::npos);
  EXPECT_EQ(given.find("connect_timeout=5"), std::string::npos);
  EXPECT_NE(pg::WithConnectionDefaults(base, 5).find("connect_timeout=5"), std::string::npos);
  // Every default is a parameter this libpq accepts.
  pqxx::connection with_defaults(pg::WithConnectionDefaults(base, 5));
  EXPECT_TRUE(with_defaults.is_open());
}

}  // namespace
}  // namespace bblib::testing
