// Many clients posting overlapping experiences (the same evaluations, retries of the same ids)
// at once. Exactly: the server's statistics equal, bit for bit, a single-threaded replay of the
// experiences it stored, in its commit order (experiences.id, the fold order of
// storage/evaluation_table.h), into a fresh library through one client. Independently of the
// server's order: the stored experiences are the posted ones, each once, with the posted values
// bit for bit, and the counts equal a fixed-order reference exactly, its means and spreads to the
// last bits that the order of floating-point accumulation can change (1e-12 relative).
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/context.h"
#include "core/evaluation.h"
#include "core/experience.h"
#include "core/schema.h"
#include "core/stats.h"
#include "storage/store.h"
#include "tests/server/server_fixture.h"
#include "tests/testing/read_only_store.h"

namespace bblib {
namespace {

using testing::TestServer;

constexpr int kThreads = 8;
constexpr int kPerThread = 120;
constexpr int kTotal = kThreads * kPerThread;

// Experience k (0 <= k < kTotal) is thread k / kPerThread's i-th, i = k % kPerThread: slope_x
// bin i % 4 and setup "real" when i % 3 == 0 (else "sim"), so each of 8 evaluations gets
// experiences from every thread; every 17th is a failure. The values are not round, so the
// order of accumulation changes the last bits of the means; three features carry a cycle std,
// four a std of 0 (posted as plain numbers), three none.
Experience Posted(int k) {
  const int i = k % kPerThread;
  Experience e;
  e.experience_id = "t" + std::to_string(k / kPerThread) + "-" + std::to_string(i);
  e.configuration = "walk";
  e.setup = i % 3 == 0 ? "real" : "sim";
  e.source = "op1";
  e.outcome = k % 17 == 0 ? Outcome::kFailure : Outcome::kOk;
  e.state = {0.04, 5.0 * (i % 4) + 0.001 * (k % 7), -1.0, 0.12};
  e.performance = {
      {30 + (k * 7) % 23 + k / 977.0, 2 + (k % 11) / 3.0},  // velocity_x
      {((k * 5) % 17) / 7.0 - 1, 0},                        // velocity_y
      {0, 0},                                               // turn_rate
      {250 + (k % 9) / 9.0, kAbsent},                       // body_height
      {890, 0},                                             // body_width
      {140 + (k % 13) * 0.1, kAbsent},                      // ssm
      {20, 0},                                              // dsa
      {0.73 + (k % 5) / 1000.0, kAbsent},                   // epd
      {119 + ((k * 3) % 29) / 3.0, 10 + (k % 7) / 7.0},     // power
      {4 + (k % 3) / 10.0, 0.5 + (k % 4) / 8.0},            // body_vibration
  };
  return e;
}

// %.17g: every double reads back as itself (the server parses numbers correctly rounded).
std::string Number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", x);
  return buffer;
}

// The JSON body of POST /experiences for `e`: a plain number is {"mean": x, "std": 0} (SPEC
// section 5), {"mean": x} gives no cycle std.
std::string Body(const Experience& e, const Schema& schema) {
  std::string out = "{\"experience_id\": \"" + e.experience_id + "\", \"configuration\": \"" +
                    e.configuration + "\", \"setup\": \"" + e.setup + "\", \"source\": \"" +
                    e.source + "\", \"outcome\": \"" + OutcomeName(e.outcome) + "\", \"state\": {";
  for (std::size_t i = 0; i < e.state.size(); ++i) {
    out += (i > 0 ? ", \"" : "\"") + schema.state[i].name + "\": " + Number(e.state[i]);
  }
  out += "}, \"performance\": {";
  for (std::size_t i = 0; i < e.performance.size(); ++i) {
    const PerformanceValue& v = e.performance[i];
    out += (i > 0 ? ", \"" : "\"") + schema.performance[i].name + "\": ";
    if (std::isnan(v.std)) {
      out += "{\"mean\": " + Number(v.mean) + "}";
    } else if (v.std == 0 && !std::signbit(v.std)) {
      out += Number(v.mean);
    } else {
      out += "{\"mean\": " + Number(v.mean) + ", \"std\": " + Number(v.std) + "}";
    }
  }
  return out + "}}";
}

// An evaluation of configuration "walk" by (setup, context bins).
using Key = std::pair<std::string, std::vector<int>>;

Key KeyOf(const Experience& e, const Schema& schema) {
  return {e.setup, Context::Discretize(schema, e.state).bins};
}

// SPEC section 2's update, in the order given: n, failures, Welford per feature, cycle std.
void Fold(const Experience& e, EvaluationStats* stats) {
  stats->features.resize(e.performance.size());
  ++stats->n;
  if (e.outcome == Outcome::kFailure) ++stats->failures;
  for (std::size_t i = 0; i < e.performance.size(); ++i) {
    if (std::isnan(e.performance[i].mean)) continue;
    stats->features[i].Add(e.performance[i].mean);
    if (!std::isnan(e.performance[i].std)) stats->features[i].AddCycleStd(e.performance[i].std);
  }
}

void DefineWalk(TestServer& server) {
  auto client = server.Client();
  auto behavior = client.Post(
      "/v1/casebases/hexapod/behaviors",
      R"({"name": "p", "type": "parameter", "parameters": {"a": {"b": 1}}})", "application/json");
  ASSERT_TRUE(behavior && behavior->status == 201);
  auto configuration = client.Post(
      "/v1/casebases/hexapod/configurations",
      R"({"name": "walk", "merge_type": "wta", "behaviors": {"p": 1}})", "application/json");
  ASSERT_TRUE(configuration && configuration->status == 201);
}

// A closed library as read back: its experiences' commit order, the experiences and the
// evaluations (read-only store).
struct Library {
  std::vector<std::string> commit_order;          // experience_ids by experiences.id
  std::map<std::string, Experience> experiences;  // by experience_id
  std::map<Key, EvaluationStats> evaluations;
};

void ReadLibrary(const std::string& db, Library* out) {
  // The commit order is in no read API (Store::Read sorts by origin and experience_id).
  sqlite3* handle = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(handle, "SELECT experience_id FROM experiences ORDER BY id", -1,
                               &stmt, nullptr),
            SQLITE_OK);
  while (stmt != nullptr && sqlite3_step(stmt) == SQLITE_ROW) {
    out->commit_order.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0)));
  }
  sqlite3_finalize(stmt);
  sqlite3_close(handle);
  auto store = testing::OpenReadOnly(db);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  auto content = (*store)->Read("hexapod");
  ASSERT_TRUE(content.ok()) << content.status().ToString();
  ASSERT_EQ(content->casebases.size(), 1u);
  for (const Experience& e : content->casebases[0].experiences) {
    EXPECT_TRUE(out->experiences.emplace(e.experience_id, e).second) << e.experience_id;
  }
  auto evaluations = (*store)->ListEvaluations("hexapod", {});
  ASSERT_TRUE(evaluations.ok()) << evaluations.status().ToString();
  for (const EvaluationRecord& r : *evaluations) {
    EXPECT_EQ(r.configuration, "walk");
    EXPECT_TRUE(out->evaluations.emplace(Key{r.setup, r.context.bins}, r.stats).second);
  }
}

std::uint64_t Bits(double x) { return std::bit_cast<std::uint64_t>(x); }

void ExpectBitIdentical(const EvaluationStats& a, const EvaluationStats& b,
                        const std::string& where) {
  EXPECT_EQ(a.n, b.n) << where;
  EXPECT_EQ(a.failures, b.failures) << where;
  ASSERT_EQ(a.features.size(), b.features.size()) << where;
  for (std::size_t f = 0; f < a.features.size(); ++f) {
    const FeatureStats& x = a.features[f];
    const FeatureStats& y = b.features[f];
    const std::string at = where + ", feature " + std::to_string(f);
    EXPECT_EQ(x.count, y.count) << at;
    EXPECT_EQ(Bits(x.mean), Bits(y.mean))
        << at << ": mean " << Number(x.mean) << " vs " << Number(y.mean);
    EXPECT_EQ(Bits(x.m2), Bits(y.m2)) << at << ": m2 " << Number(x.m2) << " vs " << Number(y.m2);
    EXPECT_EQ(x.cycle_count, y.cycle_count) << at;
    EXPECT_EQ(Bits(x.cycle_mean), Bits(y.cycle_mean))
        << at << ": cycle_mean " << Number(x.cycle_mean) << " vs " << Number(y.cycle_mean);
  }
}

std::string Where(const Key& key) {
  std::string out = "setup " + key.first + ", bins";
  for (int bin : key.second) out += " " + std::to_string(bin);
  return out;
}

TEST(ConcurrencyTest, OverlappingWritersEqualASingleThreadedReference) {
  const Schema schema = ReferenceHexapodSchema();
  std::vector<Experience> posted;
  for (int k = 0; k < kTotal; ++k) posted.push_back(Posted(k));
  TestServer server;
  DefineWalk(server);
  ASSERT_FALSE(HasFatalFailure());
  // Each thread posts its own experiences and re-posts the previous thread's (retries).
  std::atomic<int> failures{0};
  std::atomic<int> duplicates{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      auto client = server.Client();
      for (int i = 0; i < kPerThread; ++i) {
        for (int who : {t, (t + kThreads - 1) % kThreads}) {
          auto r = client.Post("/v1/casebases/hexapod/experiences",
                               Body(posted[static_cast<std::size_t>(who * kPerThread + i)], schema),
                               "application/json");
          if (!r || (r->status != 201 && r->status != 200)) {
            ++failures;
          } else if (r->status == 200) {
            ++duplicates;
          }
        }
      }
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(duplicates.load(), kTotal);  // every id was posted twice
  server.Shutdown();
  Library stored;
  ReadLibrary(server.db(), &stored);
  ASSERT_FALSE(HasFatalFailure());

  // Independent of the server's order: each posted experience stored once, as posted.
  ASSERT_EQ(stored.commit_order.size(), static_cast<std::size_t>(kTotal));
  ASSERT_EQ(stored.experiences.size(), static_cast<std::size_t>(kTotal));
  for (const Experience& p : posted) {
    auto found = stored.experiences.find(p.experience_id);
    ASSERT_NE(found, stored.experiences.end()) << p.experience_id;
    const Experience& s = found->second;
    EXPECT_EQ(s.setup, p.setup) << p.experience_id;
    EXPECT_EQ(s.outcome, p.outcome) << p.experience_id;
    ASSERT_EQ(s.state.size(), p.state.size());
    ASSERT_EQ(s.performance.size(), p.performance.size());
    for (std::size_t i = 0; i < p.state.size(); ++i) {
      EXPECT_EQ(Bits(s.state[i]), Bits(p.state[i])) << p.experience_id << " state " << i;
    }
    for (std::size_t i = 0; i < p.performance.size(); ++i) {
      EXPECT_EQ(Bits(s.performance[i].mean), Bits(p.performance[i].mean))
          << p.experience_id << " performance " << i;
      EXPECT_EQ(Bits(s.performance[i].std), Bits(p.performance[i].std))
          << p.experience_id << " performance std " << i;
    }
  }
  // The fixed-order reference: counts exact, means and spreads to the rounding of the order.
  std::map<Key, EvaluationStats> reference;
  for (const Experience& p : posted) Fold(p, &reference[KeyOf(p, schema)]);
  ASSERT_EQ(stored.evaluations.size(), 8u);
  ASSERT_EQ(reference.size(), 8u);
  int off_fixed_order = 0;  // evaluations whose bits differ from the fixed order's
  for (const auto& [key, want] : reference) {
    auto found = stored.evaluations.find(key);
    ASSERT_NE(found, stored.evaluations.end()) << Where(key);
    const EvaluationStats& got = found->second;
    EXPECT_EQ(got.n, want.n) << Where(key);
    EXPECT_EQ(got.failures, want.failures) << Where(key);
    ASSERT_EQ(got.features.size(), want.features.size());
    bool same_bits = true;
    for (std::size_t f = 0; f < want.features.size(); ++f) {
      const FeatureStats& g = got.features[f];
      const FeatureStats& w = want.features[f];
      EXPECT_EQ(g.count, w.count) << Where(key) << " feature " << f;
      EXPECT_EQ(g.cycle_count, w.cycle_count) << Where(key) << " feature " << f;
      EXPECT_NEAR(g.mean, w.mean, 1e-12 * std::abs(w.mean)) << Where(key) << " feature " << f;
      EXPECT_NEAR(g.m2, w.m2, 1e-9 * w.m2) << Where(key) << " feature " << f;
      EXPECT_NEAR(g.cycle_mean, w.cycle_mean, 1e-12 * w.cycle_mean) << Where(key);
      same_bits = same_bits && Bits(g.mean) == Bits(w.mean) && Bits(g.m2) == Bits(w.m2) &&
                  Bits(g.cycle_mean) == Bits(w.cycle_mean);
    }
    if (!same_bits) ++off_fixed_order;
  }
  RecordProperty("evaluations_off_the_fixed_order_bits", off_fixed_order);

  // Exact: one client replays the stored experiences in the server's commit order into a fresh
  // library, one experience per request; every statistic is the server's, bit for bit.
  TestServer replay;
  DefineWalk(replay);
  ASSERT_FALSE(HasFatalFailure());
  {
    auto client = replay.Client();
    for (const std::string& id : stored.commit_order) {
      auto found = stored.experiences.find(id);
      ASSERT_NE(found, stored.experiences.end()) << id;
      auto r = client.Post("/v1/casebases/hexapod/experiences", Body(found->second, schema),
                           "application/json");
      ASSERT_TRUE(r && r->status == 201) << id;
    }
  }
  replay.Shutdown();
  Library replayed;
  ReadLibrary(replay.db(), &replayed);
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_EQ(replayed.commit_order, stored.commit_order);
  ASSERT_EQ(replayed.evaluations.size(), stored.evaluations.size());
  for (const auto& [key, served] : stored.evaluations) {
    auto found = replayed.evaluations.find(key);
    ASSERT_NE(found, replayed.evaluations.end()) << Where(key);
    ExpectBitIdentical(served, found->second, Where(key));
  }
}

}  // namespace
}  // namespace bblib
