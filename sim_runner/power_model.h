// The electrical power model of the simulated robot (docs/simulation.md, after
// shared/notes/ode-hexapod.md): per joint the mechanical power |tau * omega| plus a copper loss
// k * tau^2 (motor winding resistance), plus a constant base load for electronics and sensors:
//   P = sum_j (|tau_j omega_j| + k tau_j^2) + P_base,  k = 0.03 W/(N m)^2, P_base = 92 W,
// so that holding up the body costs power (about 100 W standing, as the paper's robot).
// Plain value, thread-compatible.
#pragma once

#include <cmath>

#include "sim_runner/hexapod.h"

namespace bblib::sim {

struct PowerModel {
  double copper_loss = 0.03;  // W / (N m)^2
  double base_load = 92.0;    // W

  // Instantaneous power (W) from the joint torques and rates of the last physics step.
  double Power(const Hexapod& robot) const {
    double p = base_load;
    for (int j = 0; j < Hexapod::kJoints; ++j) {
      const double tau = robot.JointTorque(j);
      p += std::abs(tau * robot.JointRate(j)) + copper_loss * tau * tau;
    }
    return p;
  }
};

}  // namespace bblib::sim
