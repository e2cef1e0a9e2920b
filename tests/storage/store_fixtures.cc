#include "tests/storage/store_fixtures.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <sstream>

#ifdef BBLIB_HAVE_POSTGRES
#include <pqxx/pqxx>
#endif

#include "core/canonical.h"
#include "core/context.h"

namespace bblib::testing {

std::string BackendName(const ::testing::TestParamInfo<Backend>& info) {
  return info.param == Backend::kSqlite ? "Sqlite" : "Postgres";
}

void PrintTo(Backend backend, std::ostream* out) {
  *out << (backend == Backend::kSqlite ? "Sqlite" : "Postgres");
}

std::string PostgresTestUrl() {
  const char* url = std::getenv("BBLIB_TEST_PG_URL");
  if (url != nullptr && *url != '\0') return url;
  for (const char* name : {"PGHOST", "PGDATABASE"}) {
    const char* value = std::getenv(name);
    if (value != nullptr && *value != '\0') return "postgresql://";
  }
  return "";
}

namespace {

// `url` with the search_path set to `schema` (libpq's options parameter, percent-encoded).
std::string WithSchema(const std::string& url, const std::string& schema) {
  return url + (url.find('?') == std::string::npos ? "?" : "&") +
         "options=-csearch_path%3D" + schema;
}

}  // namespace

LibraryPlace::~LibraryPlace() {
#ifdef BBLIB_HAVE_POSTGRES
  if (schemas_.empty()) return;
  try {
    pqxx::connection connection(PostgresTestUrl());
    pqxx::nontransaction drop(connection);
    for (const auto& [name, schema] : schemas_) {
      drop.exec("DROP SCHEMA IF EXISTS " + schema + " CASCADE");
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "cannot drop the test schemas: " << e.what();
  }
#endif
}

std::string LibraryPlace::Location(const std::string& name) {
  if (backend_ == Backend::kSqlite) return dir_.File(name);
  auto found = schemas_.find(name);
  if (found == schemas_.end()) {
    static std::atomic<int> counter{0};
    std::string schema = "bblib_t" + std::to_string(::getpid()) + "_" +
                         std::to_string(counter++) + "_";
    for (char c : name.substr(0, 16)) {
      bool plain = std::isalnum(static_cast<unsigned char>(c)) != 0;
      schema.push_back(plain ? static_cast<char>(std::tolower(static_cast<unsigned char>(c)))
                             : '_');
    }
#ifdef BBLIB_HAVE_POSTGRES
    try {
      pqxx::connection connection(PostgresTestUrl());
      pqxx::nontransaction create(connection);
      create.exec("DROP SCHEMA IF EXISTS " + schema + " CASCADE; CREATE SCHEMA " + schema);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "cannot create the test schema " << schema << ": " << e.what();
    }
#endif
    found = schemas_.emplace(name, schema).first;
  }
  return WithSchema(PostgresTestUrl(), found->second);
}

std::string LibraryPlace::SchemaOf(const std::string& name) const {
  auto found = schemas_.find(name);
  return found == schemas_.end() ? "" : found->second;
}

void StoreTest::SetUp() {
  if (GetParam() == Backend::kPostgres) {
#ifndef BBLIB_HAVE_POSTGRES
    GTEST_SKIP() << "built without PostgreSQL support (BBLIB_POSTGRES=OFF)";
#endif
    if (PostgresTestUrl().empty()) {
      GTEST_SKIP() << "no PostgreSQL server for tests: set BBLIB_TEST_PG_URL or PGHOST "
                      "(./scripts/test runs the suite inside pg_virtualenv)";
    }
  }
  place_ = std::make_unique<LibraryPlace>(GetParam());
}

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

std::pair<std::string, std::string> PgRestartCommands() {
  const char* given = std::getenv("BBLIB_TEST_PG_RESTART");
  if (given != nullptr && *given != '\0') {
    std::string text = given;
    std::size_t split = text.find(';');
    if (split == std::string::npos) return {};
    return {text.substr(0, split), text.substr(split + 1)};
  }
  const char* version = std::getenv("PGVERSION");
  if (version == nullptr || std::system("command -v pg_ctlcluster >/dev/null 2>&1") != 0) {
    return {};
  }
  std::string cluster = std::string("pg_ctlcluster ") + version + " regress ";
  return {cluster + "stop -m fast >/dev/null 2>&1", cluster + "start >/dev/null 2>&1"};
}

bool SameBits(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

void ExpectSameExperience(const Experience& want, const Experience& got) {
  SCOPED_TRACE(want.experience_id);
  EXPECT_EQ(got.origin, want.origin);
  EXPECT_EQ(got.configuration, want.configuration);
  EXPECT_EQ(got.setup, want.setup);
  EXPECT_EQ(got.source, want.source);
  EXPECT_EQ(got.outcome, want.outcome);
  EXPECT_EQ(got.committed_at_ms, want.committed_at_ms);
  ASSERT_EQ(got.state.size(), want.state.size());
  ASSERT_EQ(got.performance.size(), want.performance.size());
  for (std::size_t i = 0; i < want.state.size(); ++i) {
    EXPECT_TRUE(SameBits(got.state[i], want.state[i])) << "state " << i << ": " << got.state[i];
  }
  for (std::size_t i = 0; i < want.performance.size(); ++i) {
    EXPECT_TRUE(SameBits(got.performance[i].mean, want.performance[i].mean)) << "mean " << i;
    EXPECT_TRUE(SameBits(got.performance[i].std, want.performance[i].std)) << "std " << i;
  }
}

}  // namespace bblib::testing
