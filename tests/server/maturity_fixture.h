// A small library for the maturity route, CLI and dashboard tests, posted through the HTTP API
// of a TestServer. Hand-computed facts of it (docs/maturity.md has the rules):
//   configurations walk (pattern weight 1) and turn (pattern weight 0.5); contexts
//   ctx0 = {step_hazard 0, slope_x 0, slope_y 0, roughness 0.1} and ctx1 = ctx0 with slope_x 5.
//   e1, e2: walk, sim, op1, ctx0, velocity_x 50 and 70    -> evaluation walk/ctx0/sim, n 2
//   e3:     walk, real, op2, ctx0, velocity_x 40          -> evaluation walk/ctx0/real, n 1
//   e4:     turn, sim, op2, ctx1, velocity_x 0, turn 5    -> evaluation turn/ctx1/sim, n 1
//   velocity_y is 0 and turn_rate 0 elsewhere; the other features are constant.
#pragma once

#include <string>

#include "tests/server/server_fixture.h"

namespace bblib::testing {

// One experience body (a JSON object).
std::string MaturityExperience(const std::string& id, const std::string& configuration,
                               const std::string& setup, const std::string& source, double slope_x,
                               double velocity_x, double turn_rate);

// Posts the behavior, the two configurations and e1..e4; `token` is the write token or empty.
void SeedMaturityLibrary(TestServer& server, const std::string& token = "");

}  // namespace bblib::testing
