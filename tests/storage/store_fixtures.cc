#include "tests/storage/store_fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/canonical.h"
#include "core/context.h"

namespace bblib::testing {

std::unique_ptr<Store> MustOpen(const std::string& path, OpenOptions options) {
  auto store = OpenStore(path, options);
  EXPECT_TRUE(store.ok()) << store.status().ToString();
  if (!store.ok()) return nullptr;
  return std::move(store).value();
}

Behavior ParameterBehavior(const std::string& name, double speed) {
  Behavior b;
  b.name = name;
  b.kind = BehaviorKind::kParameter;
  b.parameters = {{"walking_speed.SpeedX", speed}, {"posture.BodyHeight", 0.25}};
  return b;
}

ConfigurationSpec Config(const std::string& name, const std::string& behavior) {
  ConfigurationSpec spec;
  spec.name = name;
  spec.behaviors = {{behavior, 1.0}};
  spec.merge_type = "wta";
  return spec;
}

void Populate(Store& store) {
  ASSERT_TRUE(store.CreateCaseBase(ReferenceHexapodSchema()).ok());
  for (int i = 1; i <= 3; ++i) {
    std::string n = std::to_string(i);
    ASSERT_TRUE(store.PutBehavior("hexapod", ParameterBehavior("b" + n, 40.0 * i),
                                  NamePolicy::kConflict).ok());
    ASSERT_TRUE(store.PutConfiguration("hexapod", Config("c" + n, "b" + n),
                                       NamePolicy::kConflict).ok());
  }
}

Experience RandomExperience(std::mt19937_64& rng, const Schema& schema, const std::string& id,
                            const std::string& configuration, const std::string& setup,
                            const std::string& source) {
  Experience e;
  e.experience_id = id;
  e.configuration = configuration;
  e.setup = setup;
  e.source = source;
  std::uniform_int_distribution<int> bin(0, 2);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  for (const auto& f : schema.state) e.state.push_back(f.min + (bin(rng) + jitter(rng)) * f.step);
  std::uniform_real_distribution<double> unit(0, 1);
  for (const auto& f : schema.performance) {
    e.performance.push_back({f.min + unit(rng) * (f.max - f.min), unit(rng) * 3});
  }
  e.outcome = unit(rng) < 0.2 ? Outcome::kFailure : Outcome::kOk;
  return e;
}

std::vector<Experience> RandomExperiences(std::uint64_t seed, int count, const std::string& prefix,
                                          const std::string& source) {
  std::mt19937_64 rng(seed);
  Schema schema = ReferenceHexapodSchema();
  std::vector<Experience> out;
  for (int i = 0; i < count; ++i) {
    std::string configuration = "c" + std::to_string(1 + i % 2);
    std::string setup = i % 3 == 0 ? "real" : "sim";
    out.push_back(RandomExperience(rng, schema, prefix + std::to_string(i), configuration, setup,
                                   source));
  }
  return out;
}

namespace {

std::string Num(double v) { return std::isnan(v) ? "nan" : FormatNumber(v); }

}  // namespace

std::string Dump(Store& store) {
  std::ostringstream out;
  auto content = store.Read("");
  if (!content.ok()) return "read failed: " + content.status().ToString();
  for (const auto& cb : content->casebases) {
    out << "casebase " << cb.schema.name << " state " << cb.schema.state.size() << " perf "
        << cb.schema.performance.size() << "\n";
    for (const auto& b : cb.behaviors) {
      out << " behavior " << b.name << " " << b.Hash();
      for (const auto& a : b.aliases) out << " alias " << a;
      out << "\n";
    }
    for (const auto& c : cb.configurations) {
      out << " configuration " << c.name << " topology " << c.topology << " " << c.merge_type;
      for (const auto& [b, w] : c.behaviors) out << " " << b << "=" << Num(w);
      for (const auto& a : c.aliases) out << " alias " << a;
      out << "\n";
    }
    for (const auto& e : cb.experiences) {
      out << " experience " << e.origin << "/" << e.experience_id << " " << e.configuration
          << " " << e.setup << " " << e.source << " " << OutcomeName(e.outcome) << " "
          << e.committed_at_ms;
      for (double v : e.state) out << " " << Num(v);
      for (const auto& p : e.performance) out << " " << Num(p.mean) << "/" << Num(p.std);
      out << "\n";
    }
    for (const auto& a : cb.aggregates) {
      out << " aggregate " << a.digest << " " << a.configuration << " " << a.setup << " "
          << a.source << " " << a.context.Key(cb.schema) << " n " << a.stats.n << "\n";
    }
    auto evaluations = store.ListEvaluations(cb.schema.name, {});
    if (!evaluations.ok()) return "list failed: " + evaluations.status().ToString();
    for (const auto& r : *evaluations) {
      out << " evaluation " << r.configuration << " " << r.context.Key(cb.schema) << " "
          << r.setup << " n " << r.stats.n << " failures " << r.stats.failures;
      for (const auto& f : r.stats.features) {
        out << " [" << f.count << " " << Num(f.mean) << " " << Num(f.m2) << " " << f.cycle_count
            << " " << Num(f.cycle_mean) << "]";
      }
      out << "\n";
    }
  }
  auto counts = store.Count("");
  if (counts.ok()) {
    out << "counts " << counts->behaviors << " " << counts->configurations << " "
        << counts->contexts << " " << counts->evaluations << " " << counts->experiences << " "
        << counts->aggregates << " " << counts->failures << "\n";
  }
  return out.str();
}

std::map<std::string, ReferenceStats> TwoPass(const Schema& schema,
                                              const std::vector<Experience>& experiences) {
  std::map<std::string, std::vector<const Experience*>> groups;
  for (const auto& e : experiences) {
    std::string key = e.configuration + "|" + Context::Discretize(schema, e.state).Key(schema) +
                      "|" + e.setup;
    groups[key].push_back(&e);
  }
  std::map<std::string, ReferenceStats> out;
  std::size_t width = schema.performance.size();
  for (const auto& [key, members] : groups) {
    ReferenceStats r;
    r.mean.assign(width, 0);
    r.m2.assign(width, 0);
    r.cycle_mean.assign(width, 0);
    r.count.assign(width, 0);
    r.cycle_count.assign(width, 0);
    // First pass: sums; second pass: squared deviations from the mean.
    for (const Experience* e : members) {
      ++r.n;
      if (e->outcome == Outcome::kFailure) ++r.failures;
      for (std::size_t i = 0; i < width; ++i) {
        if (std::isnan(e->performance[i].mean)) continue;
        ++r.count[i];
        r.mean[i] += e->performance[i].mean;
        if (!std::isnan(e->performance[i].std)) {
          ++r.cycle_count[i];
          r.cycle_mean[i] += e->performance[i].std;
        }
      }
    }
    for (std::size_t i = 0; i < width; ++i) {
      if (r.count[i] > 0) r.mean[i] /= static_cast<double>(r.count[i]);
      if (r.cycle_count[i] > 0) r.cycle_mean[i] /= static_cast<double>(r.cycle_count[i]);
    }
    for (const Experience* e : members) {
      for (std::size_t i = 0; i < width; ++i) {
        if (std::isnan(e->performance[i].mean)) continue;
        double d = e->performance[i].mean - r.mean[i];
        r.m2[i] += d * d;
      }
    }
    out[key] = r;
  }
  return out;
}

std::string EvaluationKeyOf(const Schema& schema, const EvaluationRecord& record) {
  return record.configuration + "|" + record.context.Key(schema) + "|" + record.setup;
}

}  // namespace bblib::testing
