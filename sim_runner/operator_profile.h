// The five scripted operators (SPEC section 8), each a ConfigurationChooser with its own style,
// so that the libraries they build differ the way the paper's operators' did:
//   op1 cautious  slow, high lift-first swings, wave gait on slopes, holds a choice 3 cycles;
//   op2 fast      fast and low, reacts late to steps, holds 2 cycles;
//   op3 explorer  draws new parametrizations at random from wide ranges every 2-4 cycles;
//   op4 tuner     nudges one parameter every cycle (few evaluations per configuration);
//   op5 steady    moderate and adaptive, but never turns in place.
// Parameters are rounded to a grid (10 mm/s, 10 mm, 50 ms, 1 cm, 1 deg), so an operator
// returning to a setting reuses its configuration, named `<source>-c<NNN>` in order of first
// use. Deterministic for a seed. Thread-compatible.
#pragma once

#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "sim_runner/simulation.h"

namespace bblib::sim {

class OperatorProfile : public ConfigurationChooser {
 public:
  // `id` is op1..op5; `source` prefixes the configuration names.
  static Result<std::unique_ptr<OperatorProfile>> Create(const std::string& id,
                                                         const std::string& source,
                                                         std::uint64_t seed);
  static std::vector<std::string> Ids() { return {"op1", "op2", "op3", "op4", "op5"}; }

  Decision Choose(const CycleContext& context) override;
  FollowerSettings Follower() const override { return follower_; }
  const std::string& style() const { return style_; }

 private:
  OperatorProfile(int number, std::string source, std::uint64_t seed);
  GaitParams Propose(const CycleContext& context);
  Decision Named(GaitParams params);
  double Uniform(double lo, double hi);

  int number_;
  std::string source_;
  std::string style_;
  std::mt19937_64 rng_;
  FollowerSettings follower_;
  int hold_ = 0;  // cycles left before the next change
  GaitParams current_;
  bool started_ = false;
  std::map<std::string, std::string> names_;  // canonical parameters -> configuration name
};

// Rounds the parameters to the operators' grid and into the table's ranges.
GaitParams QuantizeParams(const GaitParams& params);

}  // namespace bblib::sim
