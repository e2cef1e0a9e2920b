// Test fixtures for the store: behaviors, configurations and random experiences on the
// reference hexapod schema (fixed seeds), a text dump of everything a store holds (to assert
// that a failed call changed nothing), and a two-pass reference of evaluation statistics.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <ostream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "core/experience.h"
#include "core/schema.h"
#include "storage/store.h"
#include "tests/testing/temp_dir.h"

namespace bblib::testing {

// Doubles equal bit for bit, or both NaN ("not given").
bool SameBits(double a, double b);
// Expects `got` to hold `want`'s fields, its values bit for bit (SameBits).
void ExpectSameExperience(const Experience& want, const Experience& got);

// The engines the storage suite runs against.
enum class Backend { kSqlite, kPostgres };
std::string BackendName(const ::testing::TestParamInfo<Backend>& info);
void PrintTo(Backend backend, std::ostream* out);  // gtest's name for the parameter

// The PostgreSQL server tests use: BBLIB_TEST_PG_URL, or "postgresql://" (libpq's environment
// defaults) when PGHOST or PGDATABASE is set, as pg_virtualenv does; empty when none is set.
std::string PostgresTestUrl();

// The commands that stop and start the test cluster: BBLIB_TEST_PG_RESTART="stop;start", or
// pg_virtualenv's cluster (PGVERSION set, cluster "regress", pg_ctlcluster); empty without one.
std::pair<std::string, std::string> PgRestartCommands();

// Where a test's libraries live: files in a temporary directory (SQLite), or one fresh
// PostgreSQL schema per library name, dropped with the place. Location(name) names the same
// library every time it is called with the same name.
class LibraryPlace {
 public:
  explicit LibraryPlace(Backend backend) : backend_(backend) {}
  ~LibraryPlace();
  LibraryPlace(const LibraryPlace&) = delete;
  LibraryPlace& operator=(const LibraryPlace&) = delete;

  std::string Location(const std::string& name);
  // A plain file path in the place's directory (backups, exports), for either backend.
  std::string File(const std::string& name) const { return dir_.File(name); }
  // The PostgreSQL schema of library `name` (after Location(name)); empty for SQLite.
  std::string SchemaOf(const std::string& name) const;

 private:
  Backend backend_;
  TempDir dir_;
  std::map<std::string, std::string> schemas_;  // library name -> schema
};

// A storage test run once per backend; the PostgreSQL run is skipped, saying why, when no
// server is configured (PostgresTestUrl() empty).
class StoreTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override;
  std::string Location(const std::string& name) { return place_->Location(name); }
  std::string File(const std::string& name) const { return place_->File(name); }
  LibraryPlace& place() { return *place_; }

 private:
  std::unique_ptr<LibraryPlace> place_;
};

// Instantiates the TEST_Ps of `suite` (a StoreTest subclass) for both backends.
#define BBLIB_STORE_TEST_SUITE(suite)                                                        \
  INSTANTIATE_TEST_SUITE_P(Backends, suite,                                                 \
                           ::testing::Values(::bblib::testing::Backend::kSqlite,            \
                                             ::bblib::testing::Backend::kPostgres),         \
                           ::bblib::testing::BackendName)

// Opens (creating) a store or fails the test.
std::unique_ptr<Store> MustOpen(const std::string& path, OpenOptions options = {});

Behavior ParameterBehavior(const std::string& name, double speed);
ConfigurationSpec Config(const std::string& name, const std::string& behavior);
// A case base "hexapod" with behaviors b1..b3 and configurations c1..c3 (ci uses bi).
void Populate(Store& store);

// A complete random experience: state drawn from a few bins so contexts repeat.
Experience RandomExperience(std::mt19937_64& rng, const Schema& schema, const std::string& id,
                            const std::string& configuration, const std::string& setup,
                            const std::string& source);
std::vector<Experience> RandomExperiences(std::uint64_t seed, int count, const std::string& prefix,
                                          const std::string& source);

// Everything the store holds (Read of all case bases, every evaluation, counts) as text.
std::string Dump(Store& store);

// Two-pass reference statistics per (configuration, context key, setup) of `experiences`.
struct ReferenceStats {
  std::int64_t n = 0;
  std::int64_t failures = 0;
  std::vector<double> mean, m2, cycle_mean;
  std::vector<std::int64_t> count, cycle_count;
};
std::map<std::string, ReferenceStats> TwoPass(const Schema& schema,
                                              const std::vector<Experience>& experiences);
// The key TwoPass uses for an evaluation record.
std::string EvaluationKeyOf(const Schema& schema, const EvaluationRecord& record);

}  // namespace bblib::testing
