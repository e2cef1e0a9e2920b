// Test fixtures for the store: behaviors, configurations and random experiences on the
// reference hexapod schema (fixed seeds), a text dump of everything a store holds (to assert
// that a failed call changed nothing), and a two-pass reference of evaluation statistics.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/experience.h"
#include "core/schema.h"
#include "storage/store.h"

namespace bblib::testing {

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
