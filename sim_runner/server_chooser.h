// The autonomous mode's chooser (SPEC section 8): at every step cycle it asks the server's
// case-based reasoner (POST .../query, SPEC section 4) for the configuration to run, with the
// state features of the ROI ahead and, as the task, the trajectory follower's command
// (velocity x and turn rate, weight 1; velocity y 0, weight 0.2) and the meta features dsa and
// epd toward their optimum (weight 0.1 each). The answer's resolved parameters become the gait.
// When the server has no answer (no usable candidate, unreachable), it keeps the current
// configuration (at first the fallback) and counts the miss. Built only with clients/cpp.
// Owns its client; thread-compatible.
#pragma once

#include <memory>
#include <string>

#include "core/schema.h"
#include "sim_runner/simulation.h"

namespace bblib::client {
class Client;
}

namespace bblib::sim {

class ServerChooser : public ConfigurationChooser {
 public:
  static Result<std::unique_ptr<ServerChooser>> Open(const std::string& url,
                                                     const std::string& token, Decision fallback,
                                                     const std::string& casebase = "hexapod");
  ~ServerChooser() override;

  Decision Choose(const CycleContext& context) override;
  int misses() const { return misses_; }
  const std::string& last_reason() const { return last_reason_; }

 private:
  ServerChooser(std::unique_ptr<client::Client> client, Schema schema, std::string casebase,
                Decision fallback);

  std::unique_ptr<client::Client> client_;
  Schema schema_;
  std::string casebase_;
  Decision current_;
  int misses_ = 0;
  std::string last_reason_;
};

}  // namespace bblib::sim
