// Opening libraries: reopen, migrations, version checks, refused files, read-only opens, the
// writer lock.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <random>
#include <regex>

#include "storage/casebase_table.h"
#include "storage/file_check.h"
#include "storage/migrator.h"
#ifdef BBLIB_HAVE_POSTGRES
#include "storage/postgres/pg_migrator.h"
#endif
#include "tests/storage/store_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace bblib::testing {
namespace {

namespace fs = std::filesystem;

class ReopenTest : public StoreTest {};

// The schema version a new library of `backend` has (each engine numbers its own migrations).
int LatestVersionOf(Backend backend) {
#ifdef BBLIB_HAVE_POSTGRES
  if (backend == Backend::kPostgres) return pg::LatestSchemaVersion();
#endif
  (void)backend;
  return LatestSchemaVersion();
}

void RawExec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  std::string message = error ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << message;
}

TEST_P(ReopenTest, ReopenKeepsEverything) {
  std::string path = Location("lib.db");
  std::string before, uuid;
  {
    auto store = MustOpen(path);
    Populate(*store);
    ASSERT_TRUE(store->RecordExperiences("hexapod", RandomExperiences(1, 50, "e", "op1")).ok());
    before = Dump(*store);
    uuid = store->uuid();
    EXPECT_EQ(store->schema_version(), LatestVersionOf(GetParam()));
  }
  auto store = MustOpen(path);
  EXPECT_EQ(store->uuid(), uuid);
  EXPECT_EQ(Dump(*store), before);
  EXPECT_NE(before.find("counts 3 3"), std::string::npos) << before;
  EXPECT_TRUE(std::regex_match(
      uuid, std::regex("[0-9a-f]{8}-[0-9a-f]{4}-4[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}")));
  auto other = MustOpen(Location("other.db"));
  EXPECT_NE(other->uuid(), uuid);
}

// What --sync asked for is what the engine reports back for the store's connection (the server
// puts it in /metrics): SQLite's PRAGMA synchronous follows OpenOptions::sync on every open;
// PostgreSQL reports its session's synchronous_commit.
TEST_P(ReopenTest, TheStoreReportsTheSynchronousModeOfItsConnection) {
  std::string path = Location("lib.db");
  if (GetParam() == Backend::kPostgres) {
    auto mode = MustOpen(path)->SynchronousMode();
    ASSERT_TRUE(mode.ok()) << mode.status().ToString();
    EXPECT_TRUE(std::regex_match(*mode, std::regex("on|off|local|remote_write|remote_apply")))
        << *mode;
    return;
  }
  for (SyncMode sync : {SyncMode::kFull, SyncMode::kNormal, SyncMode::kFull}) {
    OpenOptions options;
    options.sync = sync;
    auto mode = MustOpen(path, options)->SynchronousMode();
    ASSERT_TRUE(mode.ok()) << mode.status().ToString();
    EXPECT_EQ(*mode, sync == SyncMode::kFull ? "full" : "normal");
  }
}

// PRAGMA page_size of a closed file, read without bblib.
int FilePageSize(const std::string& path) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, "PRAGMA page_size", -1, &stmt, nullptr), SQLITE_OK);
  int size = sqlite3_step(stmt) == SQLITE_ROW ? sqlite3_column_int(stmt, 0) : -1;
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return size;
}

// New libraries get OpenOptions::page_size (2 KiB by default: fewer WAL bytes per commit than
// SQLite's 4 KiB); a library made with other pages keeps them, opens and takes writes as before;
// a page size that is not a power of two from 512 to 65536 is refused and creates nothing.
TEST(OpenTest, NewLibrariesGetTheirPageSizeAndOlderOnesKeepTheirs) {
  TempDir dir;
  const std::string fresh = dir.File("fresh.db");
  const std::string old = dir.File("old.db");
  const std::string small = dir.File("small.db");
  std::string old_dump;
  {
    auto store = MustOpen(fresh);
    Populate(*store);
    ASSERT_TRUE(store->RecordExperiences("hexapod", RandomExperiences(3, 40, "p", "t")).ok());
    OpenOptions four_k;
    four_k.page_size = 4096;
    auto old_store = MustOpen(old, four_k);
    Populate(*old_store);
    ASSERT_TRUE(old_store->RecordExperiences("hexapod", RandomExperiences(3, 40, "p", "t")).ok());
    old_dump = Dump(*old_store);
    OpenOptions one_k;
    one_k.page_size = 1024;
    auto small_store = MustOpen(small, one_k);
    Populate(*small_store);
  }
  EXPECT_EQ(OpenOptions::kNewLibraryPageSize, 2048);
  EXPECT_EQ(FilePageSize(fresh), OpenOptions::kNewLibraryPageSize);
  EXPECT_EQ(FilePageSize(old), 4096);
  EXPECT_EQ(FilePageSize(small), 1024);
  {
    // Reopened with the default options, the 4 KiB library stays 4 KiB and takes more writes.
    auto store = MustOpen(old);
    EXPECT_EQ(Dump(*store), old_dump);
    ASSERT_TRUE(store->RecordExperiences("hexapod", RandomExperiences(4, 30, "q", "t")).ok());
    auto fresh_store = MustOpen(fresh);
    ASSERT_TRUE(fresh_store->RecordExperiences("hexapod", RandomExperiences(4, 30, "q", "t")).ok());
    // The same writes give the same counts in both (the UUIDs and commit times differ).
    auto counts = store->Count("hexapod");
    auto fresh_counts = fresh_store->Count("hexapod");
    ASSERT_TRUE(counts.ok() && fresh_counts.ok());
    EXPECT_EQ(counts->experiences, 70);
    EXPECT_EQ(fresh_counts->experiences, 70);
    EXPECT_EQ(counts->evaluations, fresh_counts->evaluations);
  }
  EXPECT_EQ(FilePageSize(old), 4096);
  for (const std::string& path : {fresh, old, small}) {
    auto connection = Connection::Open(path, SQLITE_OPEN_READONLY, path);
    ASSERT_TRUE(connection.ok());
    auto check = (*connection)->QueryTexts("PRAGMA integrity_check");
    ASSERT_TRUE(check.ok());
    EXPECT_EQ(*check, std::vector<std::string>{"ok"}) << path;
  }
  for (int bad : {0, 256, 3000, 131072}) {
    OpenOptions options;
    options.page_size = bad;
    const std::string path = dir.File("bad" + std::to_string(bad) + ".db");
    auto store = OpenStore(path, options);
    ASSERT_FALSE(store.ok()) << bad;
    EXPECT_EQ(store.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(store.status().message().find(std::to_string(bad)), std::string::npos);
    EXPECT_FALSE(fs::exists(path)) << path;
  }
}

TEST(OpenTest, MigratesADatabaseOfTheFirstSchema) {
  TempDir dir;
  std::string path = dir.File("v1.db");
  {
    // A library as the first schema made it: migration 1 only, a UUID and a case base.
    auto connection = Connection::Open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, path);
    ASSERT_TRUE(connection.ok());
    Connection* c = connection->get();
    ASSERT_TRUE(c->Exec("PRAGMA application_id = " + std::to_string(kApplicationId)).ok());
    ASSERT_TRUE(Migrate(c, EmbeddedMigrations(), 1).ok());
    ASSERT_TRUE(c->Exec("INSERT INTO meta VALUES ('uuid', 'aaaaaaaa-bbbb-4ccc-8ddd-eeeeeeeeeeee')").ok());
    ASSERT_TRUE(InsertCaseBase(c, ReferenceHexapodSchema()).ok());
    EXPECT_EQ(*c->QueryInt("PRAGMA user_version"), 1);
  }
  auto store = MustOpen(path);
  EXPECT_EQ(store->schema_version(), LatestSchemaVersion());
  EXPECT_EQ(store->uuid(), "aaaaaaaa-bbbb-4ccc-8ddd-eeeeeeeeeeee");
  auto schema = store->GetCaseBase("hexapod");
  ASSERT_TRUE(schema.ok());
  EXPECT_EQ(*schema, ReferenceHexapodSchema());
}

TEST(OpenTest, MigrationsApplyInOrderAndAFailingOneRollsBack) {
  TempDir dir;
  std::string path = dir.File("m.db");
  auto connection = Connection::Open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, path);
  ASSERT_TRUE(connection.ok());
  Connection* c = connection->get();
  std::vector<Migration> migrations = {
      {1, "0001_a.sql", "CREATE TABLE a (x INTEGER);"},
      {2, "0002_b.sql", "CREATE TABLE b (y INTEGER); INSERT INTO a VALUES (1);"},
      {3, "0003_bad.sql", "CREATE TABLE c (z INTEGER); INSERT INTO nowhere VALUES (1);"}};
  Status status = Migrate(c, migrations);
  EXPECT_EQ(status.code(), StatusCode::kInternal);
  EXPECT_NE(status.message().find("migration 0003_bad.sql"), std::string::npos) << status.message();
  EXPECT_EQ(*c->QueryInt("PRAGMA user_version"), 2);
  EXPECT_EQ(*c->QueryInt("SELECT count(*) FROM a"), 1);
  EXPECT_EQ(*c->QueryInt("SELECT count(*) FROM sqlite_schema WHERE name = 'c'"), 0);
}

TEST(OpenTest, RefusesADatabaseNewerThanTheCode) {
  TempDir dir;
  std::string path = dir.File("new.db");
  { auto store = MustOpen(path); }
  int newer = LatestSchemaVersion() + 1;
  RawExec(path, "PRAGMA user_version = " + std::to_string(newer));
  std::string bytes = ReadFile(path);
  for (bool read_only : {false, true}) {
    OpenOptions options;
    options.read_only = read_only;
    auto store = OpenStore(path, options);
    ASSERT_FALSE(store.ok());
    EXPECT_EQ(store.status().code(), StatusCode::kFailedPrecondition);
    EXPECT_EQ(store.status().message(),
              path + " has schema version " + std::to_string(newer) +
                  ", newer than this bblib supports (" + std::to_string(LatestSchemaVersion()) +
                  "): use a newer bblib");
    EXPECT_EQ(ReadFile(path), bytes);
  }
}

TEST(OpenTest, RefusesRandomBytesAndLeavesThemUnchanged) {
  TempDir dir;
  std::string path = dir.File("noise.db");
  std::mt19937_64 rng(7);
  std::string noise(8192, '\0');
  for (char& c : noise) c = static_cast<char>(rng() & 0xff);
  WriteFile(path, noise);
  for (bool read_only : {false, true}) {
    OpenOptions options;
    options.read_only = read_only;
    auto store = OpenStore(path, options);
    ASSERT_FALSE(store.ok());
    EXPECT_EQ(store.status().code(), StatusCode::kDataLoss);
    EXPECT_EQ(store.status().message(),
              path + " is corrupt or not a bblib library: not an SQLite database");
    EXPECT_EQ(ReadFile(path), noise);
    EXPECT_FALSE(fs::exists(path + "-wal"));
  }
}

TEST(OpenTest, RefusesATruncatedLibraryAndLeavesItUnchanged) {
  TempDir dir;
  std::string path = dir.File("cut.db");
  {
    auto store = MustOpen(path);
    Populate(*store);
    ASSERT_TRUE(store->RecordExperiences("hexapod", RandomExperiences(2, 300, "e", "op1")).ok());
  }
  std::string full = ReadFile(path);
  ASSERT_GT(full.size(), 8u * 4096);
  std::string cut = full.substr(0, full.size() / 2);
  WriteFile(path, cut);
  for (bool read_only : {false, true}) {
    OpenOptions options;
    options.read_only = read_only;
    auto store = OpenStore(path, options);
    ASSERT_FALSE(store.ok());
    EXPECT_EQ(store.status().code(), StatusCode::kDataLoss);
    EXPECT_EQ(store.status().message().rfind(path + " is truncated: its header counts", 0), 0u)
        << store.status().message();
    EXPECT_EQ(ReadFile(path), cut);
  }
}

TEST(OpenTest, RefusesAForeignSqliteFileByName) {
  TempDir dir;
  std::string path = dir.File("foreign.db");
  RawExec(path, "CREATE TABLE notes (text TEXT); INSERT INTO notes VALUES ('hello');");
  std::string bytes = ReadFile(path);
  for (bool read_only : {false, true}) {
    OpenOptions options;
    options.read_only = read_only;
    auto store = OpenStore(path, options);
    ASSERT_FALSE(store.ok());
    EXPECT_EQ(store.status().code(), StatusCode::kDataLoss);
    EXPECT_EQ(store.status().message(), path + " is not a bblib library");
    EXPECT_EQ(ReadFile(path), bytes);
  }
}

TEST(OpenTest, ReadOnlyOpenLeavesNoWalAndRefusesWrites) {
  TempDir dir;
  std::string path = dir.File("ro.db");
  {
    auto store = MustOpen(path);
    Populate(*store);
  }
  ASSERT_FALSE(fs::exists(path + "-wal"));
  std::string bytes = ReadFile(path);
  {
    OpenOptions options;
    options.read_only = true;
    auto store = MustOpen(path, options);
    auto counts = store->Count("hexapod");
    ASSERT_TRUE(counts.ok());
    EXPECT_EQ(counts->configurations, 3);
    Status status = store->CreateCaseBase(ReferenceHexapodSchema());
    EXPECT_EQ(status.code(), StatusCode::kFailedPrecondition);
    EXPECT_EQ(status.message(), path + " is open read-only");
  }
  EXPECT_FALSE(fs::exists(path + "-wal"));
  EXPECT_FALSE(fs::exists(path + "-shm"));
  EXPECT_EQ(ReadFile(path), bytes);
}

TEST(OpenTest, MissingFilesAreNotCreatedWhenNotAsked) {
  TempDir dir;
  std::string path = dir.File("missing.db");
  OpenOptions read_only;
  read_only.read_only = true;
  OpenOptions no_create;
  no_create.create = false;
  for (const OpenOptions& options : {read_only, no_create}) {
    auto store = OpenStore(path, options);
    ASSERT_FALSE(store.ok());
    EXPECT_EQ(store.status().code(), StatusCode::kNotFound);
    EXPECT_EQ(store.status().message(), path + " does not exist");
    EXPECT_FALSE(fs::exists(path));
  }
}

TEST(OpenTest, WriterLockRefusesASecondHolder) {
  TempDir dir;
  std::string path = dir.File("locked.db");
  OpenOptions locked;
  locked.hold_writer_lock = true;
  std::string expected = path + " is held by a running bblib server (pid " +
                         std::to_string(::getpid()) + "); use --server URL";
  {
    auto first = MustOpen(path, locked);
    // flock locks belong to the open file description: a second open in this process conflicts.
    auto second = OpenStore(path, locked);
    ASSERT_FALSE(second.ok());
    EXPECT_EQ(second.status().code(), StatusCode::kFailedPrecondition);
    EXPECT_EQ(second.status().message(), expected);
    // Another process is refused the same way.
    pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      auto refused = OpenStore(path, locked);
      bool right = !refused.ok() && refused.status().message() == expected;
      _exit(right ? 0 : 1);
    }
    int wstatus = 0;
    ASSERT_EQ(waitpid(child, &wstatus, 0), child);
    EXPECT_TRUE(WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0);
    // Readers and backups do not need the lock.
    OpenOptions reader;
    reader.read_only = true;
    auto read = OpenStore(path, reader);
    EXPECT_TRUE(read.ok()) << read.status().ToString();
  }
  auto again = OpenStore(path, locked);
  EXPECT_TRUE(again.ok()) << again.status().ToString();
}

TEST(OpenTest, InMemoryLibrariesWork) {
  auto store = MustOpen(":memory:");
  ASSERT_NE(store, nullptr);
  Populate(*store);
  ASSERT_TRUE(store->RecordExperiences("hexapod", RandomExperiences(13, 10, "m", "op1")).ok());
  auto counts = store->Count("hexapod");
  ASSERT_TRUE(counts.ok());
  EXPECT_EQ(counts->experiences, 10);
  EXPECT_EQ(store->schema_version(), LatestSchemaVersion());
}

TEST(OpenTest, AnUnreachablePostgresLibraryIsUnavailableWithoutItsPassword) {
  // Port 1 on the loopback refuses at once.
  auto store = OpenStore("postgresql://user:secret@127.0.0.1:1/bblib", {});
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), StatusCode::kUnavailable) << store.status().ToString();
#ifdef BBLIB_HAVE_POSTGRES
  EXPECT_NE(store.status().message().find("postgresql://user:***@127.0.0.1:1/bblib"),
            std::string::npos)
      << store.status().message();
#endif
  EXPECT_EQ(store.status().message().find("secret"), std::string::npos);
}

BBLIB_STORE_TEST_SUITE(ReopenTest);

}  // namespace
}  // namespace bblib::testing
