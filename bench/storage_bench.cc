// Recording experiences, synchronous FULL (issue 2): (a) a batch of N experiences through
// Store::RecordExperiences in one transaction; (b) the floor: a bare loop issuing the same SQL
// statements with prepared statements in one transaction; (c) one transaction per experience
// through the store. Also measures the file system's fsync. Prints medians and the ratios
// a/b (throughput, want >= 0.8) and a/c (want >= 4) at the end.
//
// Run: build/bin/storage_bench [benchmark flags] [dir]   (default dir: /tmp). By default each
// benchmark runs 7 times, randomly interleaved with the others (so drift of a shared machine
// hits all alike), and the medians are compared.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "core/context.h"
#include "storage/experience_values.h"
#include "storage/store.h"

namespace {

using bblib::Experience;

std::string g_dir = "/tmp";
constexpr int kBatch = 1000;       // experiences per batch in (a) and (b)
constexpr int kSingles = 200;      // experiences per iteration in (c)
std::int64_t g_next_id = 0;        // experience ids stay unique across iterations

bblib::Schema Schema() { return bblib::ReferenceHexapodSchema(); }

// N experiences over 2 configurations, 2 setups and 9 contexts (a group commit's mix).
std::vector<Experience> MakeExperiences(int n, std::mt19937_64& rng) {
  bblib::Schema schema = Schema();
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<Experience> out;
  for (int i = 0; i < n; ++i) {
    Experience e;
    e.experience_id = "run-" + std::to_string(g_next_id++);
    e.configuration = i % 2 == 0 ? "c1" : "c2";
    e.setup = i % 4 < 2 ? "sim" : "real";
    e.source = "bench";
    for (std::size_t f = 0; f < schema.state.size(); ++f) {
      double bins = f < 2 ? static_cast<double>(rng() % 3) : 0.0;
      e.state.push_back(schema.state[f].min + bins * schema.state[f].step + 0.1 * unit(rng) *
                                                                             schema.state[f].step);
    }
    for (const auto& f : schema.performance) {
      e.performance.push_back({f.min + unit(rng) * (f.max - f.min), unit(rng)});
    }
    out.push_back(std::move(e));
  }
  return out;
}

std::unique_ptr<bblib::Store> NewLibrary(const std::string& name) {
  std::string path = g_dir + "/" + name;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  bblib::OpenOptions options;
  options.sync = bblib::SyncMode::kFull;
  auto store = bblib::OpenStore(path, options);
  if (!store.ok()) {
    std::fprintf(stderr, "%s\n", store.status().ToString().c_str());
    std::abort();
  }
  auto& s = *store.value();
  bool ok = s.CreateCaseBase(Schema()).ok();
  for (int i = 1; i <= 2; ++i) {
    bblib::Behavior b;
    b.name = "b" + std::to_string(i);
    b.parameters = {{"walking_speed.SpeedX", 50.0 * i}};
    ok = ok && s.PutBehavior("hexapod", b, bblib::NamePolicy::kConflict).ok();
    bblib::ConfigurationSpec c;
    c.name = "c" + std::to_string(i);
    c.behaviors = {{b.name, 1.0}};
    ok = ok && s.PutConfiguration("hexapod", c, bblib::NamePolicy::kConflict).ok();
  }
  if (!ok) std::abort();
  return std::move(store).value();
}

void BM_A_BatchThroughStore(benchmark::State& state) {
  auto store = NewLibrary("bench_a.db");
  std::mt19937_64 rng(1);
  for (auto _ : state) {
    state.PauseTiming();
    auto batch = MakeExperiences(kBatch, rng);
    state.ResumeTiming();
    auto report = store->RecordExperiences("hexapod", batch);
    if (!report.ok() || report->stored != kBatch) state.SkipWithError("record failed");
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}

void BM_C_OneTransactionPerExperience(benchmark::State& state) {
  auto store = NewLibrary("bench_c.db");
  std::mt19937_64 rng(3);
  for (auto _ : state) {
    state.PauseTiming();
    auto batch = MakeExperiences(kSingles, rng);
    state.ResumeTiming();
    for (const auto& e : batch) {
      if (!store->RecordExperiences("hexapod", {e}).ok()) state.SkipWithError("record failed");
    }
  }
  state.SetItemsProcessed(state.iterations() * kSingles);
}

// (b) The same statements the store issues for a batch, with values prepared beforehand.
struct Bare {
  sqlite3* db = nullptr;
  std::map<std::string, sqlite3_stmt*> statements;
  sqlite3_stmt* Get(const char* sql) {
    auto& stmt = statements[sql];
    if (stmt == nullptr && sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr) != SQLITE_OK) {
      std::abort();
    }
    sqlite3_reset(stmt);
    return stmt;
  }
  void Exec(const char* sql) {
    if (sqlite3_exec(db, sql, nullptr, nullptr, nullptr) != SQLITE_OK) std::abort();
  }
  ~Bare() {
    for (auto& [sql, stmt] : statements) sqlite3_finalize(stmt);
    sqlite3_close(db);
  }
};

void Done(sqlite3_stmt* stmt) {
  while (sqlite3_step(stmt) == SQLITE_ROW) {
  }
}

void BM_B_BareSqlLoop(benchmark::State& state) {
  std::string path = g_dir + "/bench_b.db";
  std::vector<std::int64_t> context_ids;
  {
    // Same schema and the contexts and evaluations (warmed up through the store, as (a) has).
    auto store = NewLibrary("bench_b.db");
    std::mt19937_64 warm(99);
    if (!store->RecordExperiences("hexapod", MakeExperiences(2000, warm)).ok()) std::abort();
  }
  Bare bare;
  if (sqlite3_open(path.c_str(), &bare.db) != SQLITE_OK) std::abort();
  bare.Exec("PRAGMA journal_mode = WAL");
  bare.Exec("PRAGMA synchronous = FULL");
  bare.Exec("PRAGMA foreign_keys = ON");
  bblib::Schema schema = Schema();
  // Row ids of the case base, features, configurations and contexts (outside the timing).
  auto ids = [&](const char* sql) {
    std::vector<std::int64_t> out;
    sqlite3_stmt* stmt = bare.Get(sql);
    while (sqlite3_step(stmt) == SQLITE_ROW) out.push_back(sqlite3_column_int64(stmt, 0));
    return out;
  };
  const std::size_t perf_count =
      ids("SELECT id FROM features WHERE role = 'performance' ORDER BY position").size();
  std::map<std::string, std::int64_t> config_ids = {{"c1", 0}, {"c2", 0}};
  for (auto& [name, id] : config_ids) {
    sqlite3_stmt* stmt = bare.Get("SELECT configuration_id FROM configuration_names WHERE name = ?");
    sqlite3_bind_text(stmt, 1, name.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(stmt) == SQLITE_ROW) id = sqlite3_column_int64(stmt, 0);
  }
  std::int64_t next_id = 1000000;
  std::mt19937_64 rng(2);
  for (auto _ : state) {
    state.PauseTiming();
    auto batch = MakeExperiences(kBatch, rng);
    // Precomputed: context ids, the distinct evaluations and a digest per experience.
    struct Key {
      std::int64_t configuration, context;
      std::string setup;
      bool operator<(const Key& o) const {
        return std::tie(configuration, context, setup) < std::tie(o.configuration, o.context, o.setup);
      }
    };
    std::map<Key, std::int64_t> evaluations;
    std::vector<Key> keys;
    for (const auto& e : batch) {
      std::string ctx_key = bblib::Context::Discretize(schema, e.state).Key(schema);
      sqlite3_stmt* stmt = bare.Get("SELECT id FROM contexts WHERE casebase_id = 1 AND key = ?");
      sqlite3_bind_text(stmt, 1, ctx_key.c_str(), -1, SQLITE_TRANSIENT);
      std::int64_t context = sqlite3_step(stmt) == SQLITE_ROW ? sqlite3_column_int64(stmt, 0) : 0;
      sqlite3_reset(stmt);
      keys.push_back({config_ids[e.configuration], context, e.setup});
      evaluations[keys.back()] = 0;
    }
    // Values of the store's sizes: a 64-hex digest, a 36-character origin UUID, a time in ms.
    std::string digest(64, 'a');
    const char* origin = "01234567-89ab-4cde-8f01-23456789abcd";
    std::int64_t now_ms = 1765600000000;
    std::string state_blob, performance_blob;
    state.ResumeTiming();
    bare.Exec("BEGIN IMMEDIATE");
    for (auto& [key, id] : evaluations) {
      sqlite3_stmt* find = bare.Get("SELECT id FROM evaluations WHERE configuration_id = ? AND "
                                    "context_id = ? AND setup = ?");
      sqlite3_bind_int64(find, 1, key.configuration);
      sqlite3_bind_int64(find, 2, key.context);
      sqlite3_bind_text(find, 3, key.setup.c_str(), -1, SQLITE_STATIC);
      if (sqlite3_step(find) == SQLITE_ROW) id = sqlite3_column_int64(find, 0);
      sqlite3_reset(find);
      sqlite3_stmt* n = bare.Get("SELECT n, failures, stats FROM evaluations WHERE id = ?");
      sqlite3_bind_int64(n, 1, id);
      Done(n);
    }
    for (std::size_t i = 0; i < batch.size(); ++i) {
      const Experience& e = batch[i];
      std::int64_t row = next_id++;
      sqlite3_stmt* dup = bare.Get("SELECT digest FROM experiences WHERE casebase_id = ? AND "
                                   "origin = ? AND experience_id = ?");
      sqlite3_bind_int64(dup, 1, 1);
      sqlite3_bind_text(dup, 2, origin, -1, SQLITE_STATIC);
      sqlite3_bind_text(dup, 3, e.experience_id.c_str(), -1, SQLITE_STATIC);
      Done(dup);
      // The values as the store writes them: two BLOBs in the row (experience_values.h).
      bblib::EncodeStateValues(e.state, &state_blob);
      bblib::EncodePerformanceValues(e.performance, &performance_blob);
      sqlite3_stmt* ins = bare.Get(
          "INSERT INTO experiences (id, casebase_id, origin, experience_id, digest, "
          "configuration_id, setup, source, outcome, committed_at_ms, evaluation_id, state, "
          "performance) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
      sqlite3_bind_int64(ins, 1, row);
      sqlite3_bind_int64(ins, 2, 1);
      sqlite3_bind_text(ins, 3, origin, -1, SQLITE_STATIC);
      sqlite3_bind_text(ins, 4, e.experience_id.c_str(), -1, SQLITE_STATIC);
      sqlite3_bind_text(ins, 5, digest.c_str(), -1, SQLITE_STATIC);
      sqlite3_bind_int64(ins, 6, keys[i].configuration);
      sqlite3_bind_text(ins, 7, e.setup.c_str(), -1, SQLITE_STATIC);
      sqlite3_bind_text(ins, 8, e.source.c_str(), -1, SQLITE_STATIC);
      sqlite3_bind_text(ins, 9, "ok", -1, SQLITE_STATIC);
      sqlite3_bind_int64(ins, 10, now_ms);
      sqlite3_bind_int64(ins, 11, evaluations[keys[i]]);
      sqlite3_bind_blob64(ins, 12, state_blob.data(), state_blob.size(), SQLITE_STATIC);
      sqlite3_bind_blob64(ins, 13, performance_blob.data(), performance_blob.size(),
                          SQLITE_STATIC);
      Done(ins);
    }
    // Every evaluation's n, failures and statistics BLOB in one UPDATE, as the store does.
    std::vector<bblib::FeatureStats> features(perf_count, {1, 1.0, 0.0, 1, 0.5});
    std::string stats_blob;
    bblib::EncodeFeatureStats(features, &stats_blob);
    for (auto& [key, id] : evaluations) {
      sqlite3_stmt* up = bare.Get(
          "UPDATE evaluations SET n = n + 1, failures = ?, stats = ? WHERE id = ?");
      sqlite3_bind_int64(up, 1, 0);
      sqlite3_bind_blob64(up, 2, stats_blob.data(), stats_blob.size(), SQLITE_STATIC);
      sqlite3_bind_int64(up, 3, id);
      Done(up);
    }
    bare.Exec("COMMIT");
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}

// The time of one write(4 KiB) + fsync on the benchmark's file system.
void BM_Fsync(benchmark::State& state) {
  std::string path = g_dir + "/bench_fsync.bin";
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) std::abort();
  std::string page(4096, 'x');
  for (auto _ : state) {
    if (::pwrite(fd, page.data(), page.size(), 0) != 4096 || ::fsync(fd) != 0) {
      state.SkipWithError("fsync failed");
    }
  }
  ::close(fd);
  std::filesystem::remove(path);
}

BENCHMARK(BM_A_BatchThroughStore)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_B_BareSqlLoop)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_C_OneTransactionPerExperience)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_Fsync)->Unit(benchmark::kMicrosecond);

// Keeps the median (or the single run) time per experience of each benchmark.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      bool aggregate = run.run_type == Run::RT_Aggregate;
      if (aggregate && run.aggregate_name != "median") continue;
      std::string name = run.run_name.function_name;
      double multiplier = benchmark::GetTimeUnitMultiplier(run.time_unit);
      if (aggregate || medians_.count(name) == 0 || !has_aggregate_[name]) {
        medians_[name] = run.GetAdjustedRealTime() / multiplier;
        cpu_medians_[name] = run.GetAdjustedCPUTime() / multiplier;
        has_aggregate_[name] = aggregate;
      }
    }
  }
  std::map<std::string, double> medians_;      // seconds per iteration (wall clock)
  std::map<std::string, double> cpu_medians_;  // seconds of CPU per iteration
  std::map<std::string, bool> has_aggregate_;
};

}  // namespace

int main(int argc, char** argv) {
  // Defaults first, so flags given on the command line override them.
  std::vector<char*> args = {argv[0]};
  std::string defaults[] = {"--benchmark_repetitions=7",
                            "--benchmark_enable_random_interleaving=true",
                            "--benchmark_report_aggregates_only=true"};
  for (auto& flag : defaults) args.push_back(flag.data());
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  if (count > 1) g_dir = args[1];
  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  auto& m = reporter.medians_;
  if (m.count("BM_A_BatchThroughStore") && m.count("BM_B_BareSqlLoop") &&
      m.count("BM_C_OneTransactionPerExperience")) {
    double a = m["BM_A_BatchThroughStore"] / kBatch * 1e6;  // µs per experience
    double b = m["BM_B_BareSqlLoop"] / kBatch * 1e6;
    double c = m["BM_C_OneTransactionPerExperience"] / kSingles * 1e6;
    std::printf("\nsynchronous FULL, files in %s, batch %d\n", g_dir.c_str(), kBatch);
    std::printf("(a) batch through the store:          %8.2f us/experience  %9.0f /s\n", a, 1e6 / a);
    std::printf("(b) bare SQL loop, one transaction:   %8.2f us/experience  %9.0f /s\n", b, 1e6 / b);
    std::printf("(c) one transaction per experience:   %8.2f us/experience  %9.0f /s\n", c, 1e6 / c);
    if (m.count("BM_Fsync")) std::printf("fsync (4 KiB write + fsync):          %8.2f us\n", m["BM_Fsync"] * 1e6);
    std::printf("a/b throughput: %.2f (want >= 0.8)   a/c throughput: %.1f (want >= 4)\n", b / a, c / a);
    auto& cpu = reporter.cpu_medians_;
    double cpu_a = cpu["BM_A_BatchThroughStore"] / kBatch * 1e6;
    double cpu_b = cpu["BM_B_BareSqlLoop"] / kBatch * 1e6;
    std::printf("CPU per experience: (a) %.2f us, (b) %.2f us, a/b %.2f (medians)\n", cpu_a,
                cpu_b, cpu_b / cpu_a);
  }
  benchmark::Shutdown();
  return 0;
}
