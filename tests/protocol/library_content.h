// Test helpers for library contents: field-by-field, bit-exact equality and a generator of
// random contents (fixed seeds) whose doubles come from all finite bit patterns.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <random>
#include <string>
#include <tuple>

#include "core/library.h"
#include "protocol/bagel_yaml.h"
#include "tests/testing/temp_dir.h"

namespace bblib {

inline bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b) ||
         (std::isnan(a) && std::isnan(b));
}

inline void ExpectSameStats(const FeatureStats& a, const FeatureStats& b, const std::string& what) {
  EXPECT_EQ(a.count, b.count) << what;
  EXPECT_EQ(a.cycle_count, b.cycle_count) << what;
  EXPECT_TRUE(SameBits(a.mean, b.mean)) << what << ": " << a.mean << " vs " << b.mean;
  EXPECT_TRUE(SameBits(a.m2, b.m2)) << what << ": " << a.m2 << " vs " << b.m2;
  EXPECT_TRUE(SameBits(a.cycle_mean, b.cycle_mean)) << what;
}

// Field-by-field equality with bit-exact doubles (NaN = absent compares equal to NaN).
inline void ExpectSameContent(const LibraryContent& x, const LibraryContent& y) {
  ASSERT_EQ(x.casebases.size(), y.casebases.size());
  for (std::size_t c = 0; c < x.casebases.size(); ++c) {
    const CaseBaseContent& a = x.casebases[c];
    const CaseBaseContent& b = y.casebases[c];
    EXPECT_EQ(a.schema, b.schema);
    ASSERT_EQ(a.behaviors.size(), b.behaviors.size());
    for (std::size_t i = 0; i < a.behaviors.size(); ++i) {
      const Behavior& p = a.behaviors[i];
      const Behavior& q = b.behaviors[i];
      EXPECT_EQ(p.name, q.name);
      EXPECT_EQ(p.aliases, q.aliases);
      EXPECT_EQ(p.kind, q.kind);
      EXPECT_EQ(p.graph, q.graph) << p.name;
      ASSERT_EQ(p.parameters.size(), q.parameters.size());
      for (auto it = p.parameters.begin(), jt = q.parameters.begin(); it != p.parameters.end();
           ++it, ++jt) {
        EXPECT_EQ(it->first, jt->first);
        EXPECT_TRUE(SameBits(it->second, jt->second)) << it->first << ": " << it->second;
      }
      EXPECT_EQ(p.Hash(), q.Hash());
    }
    ASSERT_EQ(a.configurations.size(), b.configurations.size());
    for (std::size_t i = 0; i < a.configurations.size(); ++i) {
      EXPECT_EQ(a.configurations[i].name, b.configurations[i].name);
      EXPECT_EQ(a.configurations[i].aliases, b.configurations[i].aliases);
      EXPECT_EQ(a.configurations[i].topology, b.configurations[i].topology);
      EXPECT_EQ(a.configurations[i].behaviors, b.configurations[i].behaviors);
      EXPECT_EQ(a.configurations[i].merge_type, b.configurations[i].merge_type);
    }
    ASSERT_EQ(a.experiences.size(), b.experiences.size());
    for (std::size_t i = 0; i < a.experiences.size(); ++i) {
      const Experience& p = a.experiences[i];
      const Experience& q = b.experiences[i];
      EXPECT_EQ(p.experience_id, q.experience_id);
      EXPECT_EQ(p.origin, q.origin);
      EXPECT_EQ(p.configuration, q.configuration);
      EXPECT_EQ(p.setup, q.setup);
      EXPECT_EQ(p.source, q.source);
      EXPECT_EQ(p.outcome, q.outcome);
      EXPECT_EQ(p.committed_at_ms, q.committed_at_ms);
      ASSERT_EQ(p.state.size(), q.state.size());
      for (std::size_t k = 0; k < p.state.size(); ++k) {
        EXPECT_TRUE(SameBits(p.state[k], q.state[k])) << p.state[k] << " vs " << q.state[k];
      }
      ASSERT_EQ(p.performance.size(), q.performance.size());
      for (std::size_t k = 0; k < p.performance.size(); ++k) {
        EXPECT_TRUE(SameBits(p.performance[k].mean, q.performance[k].mean));
        EXPECT_TRUE(SameBits(p.performance[k].std, q.performance[k].std));
      }
    }
    ASSERT_EQ(a.aggregates.size(), b.aggregates.size());
    for (std::size_t i = 0; i < a.aggregates.size(); ++i) {
      const Aggregate& p = a.aggregates[i];
      const Aggregate& q = b.aggregates[i];
      EXPECT_EQ(p.digest, q.digest);
      EXPECT_EQ(p.configuration, q.configuration);
      EXPECT_EQ(p.setup, q.setup);
      EXPECT_EQ(p.source, q.source);
      EXPECT_EQ(p.committed_at_ms, q.committed_at_ms);
      EXPECT_EQ(p.context, q.context);
      EXPECT_EQ(p.stats.n, q.stats.n);
      EXPECT_EQ(p.stats.failures, q.stats.failures);
      ASSERT_EQ(p.stats.features.size(), q.stats.features.size());
      for (std::size_t k = 0; k < p.stats.features.size(); ++k) {
        ExpectSameStats(p.stats.features[k], q.stats.features[k], p.digest);
      }
    }
  }
}

// Random content with doubles drawn from all finite bit patterns (fixed seed).
class ContentGenerator {
 public:
  explicit ContentGenerator(std::uint64_t seed) : rng_(seed) {}

  double AnyDouble() {
    while (true) {
      double x = std::bit_cast<double>(rng_());
      if (std::isfinite(x)) return x;
    }
  }
  double NonNegative() { return std::fabs(AnyDouble()); }
  std::int64_t Int(std::int64_t lo, std::int64_t hi) {
    return std::uniform_int_distribution<std::int64_t>(lo, hi)(rng_);
  }
  bool Coin() { return Int(0, 1) == 1; }
  std::string Hex64() {
    static const char* kHex = "0123456789abcdef";
    std::string out;
    for (int i = 0; i < 64; ++i) out.push_back(kHex[Int(0, 15)]);
    return out;
  }

  CaseBaseContent Make(const Schema& schema, int size) {
    CaseBaseContent c;
    c.schema = schema;
    for (int i = 0; i < size; ++i) {
      Behavior b;
      b.name = "pattern_" + std::to_string(i) + (i == 1 ? " with: odd \"name\" #1" : "");
      if (i == 2) b.aliases = {"alias_b", "123"};
      b.parameters = {{"walking_speed.SpeedX", AnyDouble()},
                      {"walking_speed.LengthFactor", -0.0},
                      {"posture.BodyHeight", AnyDouble()},
                      {"a.b.c.d", 5e-324},
                      {"top", 1e308}};
      c.behaviors.push_back(std::move(b));
    }
    std::string graph_text =
        testing::ReadFile(std::string(BBLIB_TEST_DATA_DIR) + "/paper/topology_0.yml");
    Result<Graph> graph = ParseBagelGraph(graph_text, "topology_0.yml");
    EXPECT_TRUE(graph.ok()) << graph.status().ToString();
    Behavior topology;
    topology.name = "topology_0";
    topology.kind = BehaviorKind::kGraph;
    topology.graph = graph.ok() ? *graph : Graph{};
    c.behaviors.push_back(topology);
    std::sort(c.behaviors.begin(), c.behaviors.end(),
              [](const Behavior& a, const Behavior& b) { return a.name < b.name; });
    for (int i = 0; i < size; ++i) {
      ConfigurationSpec spec;
      spec.name = "conf_" + std::to_string(i);
      spec.topology = i % 2 == 0 ? "topology_0" : "";
      spec.behaviors = {{"pattern_0", AnyDouble() > 0 ? 1.0 : 0.25}, {"pattern_2", NonNegative()}};
      spec.merge_type = i % 2 == 0 ? "wta" : "weighted";
      if (i == 0) spec.aliases = {"first"};
      c.configurations.push_back(spec);
    }
    for (int i = 0; i < 3 * size; ++i) {
      Experience e;
      e.origin = i % 3 == 0 ? "" : "0f4c1c8e-uuid-" + std::to_string(i % 2);
      e.experience_id = "run-" + std::to_string(1000 + i);
      e.configuration = "conf_" + std::to_string(i % size);
      e.setup = i % 2 ? "sim:ode-v1" : "real";
      e.source = "op" + std::to_string(i % 5);
      e.outcome = i % 4 == 0 ? Outcome::kFailure : Outcome::kOk;
      e.committed_at_ms = Int(0, std::int64_t{1} << 62);
      for (std::size_t k = 0; k < schema.state.size(); ++k) {
        e.state.push_back(k == 3 && i % 3 == 0 ? kAbsent : AnyDouble());
      }
      for (std::size_t k = 0; k < schema.performance.size(); ++k) {
        PerformanceValue v;
        if (!(k == 6 && i % 2 == 0)) v.mean = AnyDouble();
        if (!std::isnan(v.mean) && Coin()) v.std = NonNegative();
        e.performance.push_back(v);
      }
      c.experiences.push_back(std::move(e));
    }
    std::sort(c.experiences.begin(), c.experiences.end(),
              [](const Experience& a, const Experience& b) {
                return std::tie(a.origin, a.experience_id) < std::tie(b.origin, b.experience_id);
              });
    for (int i = 0; i < 2 * size; ++i) {
      Aggregate a;
      a.digest = Hex64();
      a.configuration = "conf_" + std::to_string(i % size);
      a.setup = "sim";
      a.source = i % 2 ? "paper_example" : "";
      a.committed_at_ms = Int(0, 2000000000000);
      for (const auto& f : schema.state) {
        a.context.bins.push_back(i % 5 == 0 && f.name == "roughness"
                                     ? Context::kMissing
                                     : static_cast<int>(Int(0, f.MaxBin())));
      }
      a.stats.n = Int(1, 1000000);
      a.stats.failures = Int(0, a.stats.n);
      for (std::size_t k = 0; k < schema.performance.size(); ++k) {
        FeatureStats f;
        if (k != 2) {
          f.count = Int(1, a.stats.n);
          f.mean = AnyDouble();
          f.m2 = NonNegative();
          f.cycle_count = Int(0, f.count);
          f.cycle_mean = NonNegative();
        }
        a.stats.features.push_back(f);
      }
      a.stats.features[1] = FeatureStats::FromAggregate(a.stats.n, 45, 3, 0);
      c.aggregates.push_back(std::move(a));
    }
    std::sort(c.aggregates.begin(), c.aggregates.end(),
              [](const Aggregate& a, const Aggregate& b) { return a.digest < b.digest; });
    return c;
  }

 private:
  std::mt19937_64 rng_;
};

inline Schema PentapodSchema() {
  Schema s = ReferenceHexapodSchema();
  s.name = "pentapod";
  s.state.pop_back();
  s.parameters.clear();
  return s;
}

inline LibraryContent MakeLibrary(std::uint64_t seed) {
  ContentGenerator generator(seed);
  LibraryContent content;
  content.casebases.push_back(generator.Make(ReferenceHexapodSchema(), 4));
  content.casebases.push_back(generator.Make(PentapodSchema(), 2));
  std::sort(content.casebases.begin(), content.casebases.end(),
            [](const auto& a, const auto& b) { return a.schema.name < b.schema.name; });
  return content;
}

}  // namespace bblib
