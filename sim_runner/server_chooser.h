// The autonomous mode's chooser (SPEC section 8, issue 7): at every step cycle it asks the
// server's case-based reasoner (POST .../query, SPEC section 4) for the configuration to run,
// with the state features of the ROI ahead and, as the task, the trajectory follower's command
// (velocity x and turn rate; velocity y 0; body height and width at the current pattern's) and
// the meta features toward their optimum, each with the weight of QueryWeights (the paper's by
// default). The answer's resolved parameters become the gait. When the server has no answer
// (no usable candidate, unreachable), it keeps the current configuration (at first the
// fallback) and counts the miss. Built only with clients/cpp. Owns its client;
// thread-compatible.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/schema.h"
#include "sim_runner/query_weights.h"
#include "sim_runner/simulation.h"

namespace bblib::client {
class Client;
}

namespace bblib::sim {

// Where the task's velocity x target comes from: the follower's command (capped at the running
// pattern's SpeedX, the default), or the path (the same command scaled to the follower's top
// speed of 150 mm/s, so it does not depend on the running pattern).
enum class SpeedTarget { kCommand, kPath };

struct ServerChooserOptions {
  std::string casebase = "hexapod";
  SpeedTarget speed_target = SpeedTarget::kCommand;
  std::vector<std::string> setups = {"sim", "real"};
  QueryWeights weights;
};

class ServerChooser : public ConfigurationChooser {
 public:
  // Reads the case base's schema and sizes; weights naming features it lacks are refused.
  static Result<std::unique_ptr<ServerChooser>> Open(const std::string& url,
                                                     const std::string& token, Decision fallback,
                                                     ServerChooserOptions options = {});
  ~ServerChooser() override;

  Decision Choose(const CycleContext& context) override;
  int misses() const { return misses_; }
  const std::string& last_reason() const { return last_reason_; }
  // The case base's experience count when the chooser was opened.
  std::int64_t experiences_at_open() const { return experiences_at_open_; }

 private:
  ServerChooser(std::unique_ptr<client::Client> client, Schema schema, ServerChooserOptions options,
                Decision fallback);

  double SpeedTargetOf(const CycleContext& c) const;

  std::unique_ptr<client::Client> client_;
  Schema schema_;
  ServerChooserOptions options_;
  Decision current_;
  int misses_ = 0;
  std::string last_reason_;
  std::int64_t experiences_at_open_ = 0;
};

}  // namespace bblib::sim
