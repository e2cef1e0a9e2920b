// The controller of Auerbach & Bongard (GECCO 2009, section 2.2): a continuous-time recurrent
// neural network of eight motor neurons, its genome (tau, w, theta, n) with the paper's ranges,
// random creation and mutation, and its compilation into a Bagel graph that the graph evaluator
// runs (recurrent edges carry the previous step). docs/evolution.md has the choices.
//
// Eq. 1, integrated with explicit Euler at step dt (the time step of the simulation):
//   y_i(t+1) = y_i(t) + dt/tau_i * (-y_i(t) + sum_j w_ji sigma(y_j(t) + theta_j)
//                                   + sum_k n_ki s_k(t)),   sigma(x) = 1 / (1 + e^-x),
// y(0) = 0; motor i's command is sigma(y_i(t+1) + theta_i) in (0, 1). (The paper prints
// sigma(y_j + theta_i); Beer's CTRNN, which it cites, uses theta_j: we use theta_j.)
// Plain values and pure functions, thread-safe; the RNG is the caller's.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/behavior.h"
#include "core/graph.h"
#include "core/status.h"

namespace bblib::evolution {

inline constexpr int kNeurons = 8;
inline constexpr double kTauMin = 0.1, kTauMax = 0.5;
inline constexpr double kWeightMax = 16;  // w and n in [-16, 16]
inline constexpr double kThetaMax = 1;    // theta in [-1, 1]

struct CtrnnGenome {
  std::vector<double> tau;    // [i], size kNeurons
  std::vector<double> w;      // [j * kNeurons + i]: from neuron j to neuron i
  std::vector<double> theta;  // [i]
  std::vector<double> n;      // [k * kNeurons + i]: from sensor k to neuron i
  int sensors = 0;

  int Size() const { return 2 * kNeurons + kNeurons * kNeurons + sensors * kNeurons; }
  // Value v of the flat genome (tau, w, theta, n in that order) and its range.
  double& At(int v);
  double At(int v) const;
  void Range(int v, double* lo, double* hi) const;
  bool operator==(const CtrnnGenome&) const = default;
};

// Every value uniform in its range.
CtrnnGenome RandomGenome(int sensors, std::mt19937_64* rng);
// A copy in which each value is replaced, with probability `p`, by a uniform value in its range;
// `*changed` (if given) counts the replaced values.
CtrnnGenome Mutate(const CtrnnGenome& parent, double p, std::mt19937_64* rng, int* changed = nullptr);

// The genome as parameters "ctrnn.tau.<i>", "ctrnn.w.<j>.<i>", "ctrnn.theta.<i>",
// "ctrnn.n.<sensor>.<i>" (sensor by name), and back (refusing missing or out-of-range values).
ParameterMap GenomeParameters(const CtrnnGenome& genome, const std::vector<std::string>& sensors);
Result<CtrnnGenome> GenomeFromParameters(const ParameterMap& parameters,
                                         const std::vector<std::string>& sensors);

// The network as a Bagel graph: INPUT nodes named after the sensors, per neuron a FSIGMOID node
// `sigma<i>` reading y_i of the previous step (recurrent edge), a PIPE `y<i>` (SUM) computing
// the Euler step above, a FSIGMOID `motor_sigma<i>` and an OUTPUT `motor<i>`. FSIGMOID has slope
// 4.924273, so its port scales by 1/4.924273 to give the logistic sigma.
Graph BuildCtrnnGraph(const CtrnnGenome& genome, const std::vector<std::string>& sensors,
                      double dt);

// The same update written directly (the test oracle and a fast path): one Step per time step.
class DirectCtrnn {
 public:
  DirectCtrnn(CtrnnGenome genome, double dt);
  // Advances by dt with sensor values s (size genome.sensors); returns the 8 motor commands.
  std::vector<double> Step(const std::vector<double>& s);
  const std::vector<double>& state() const { return y_; }

 private:
  CtrnnGenome genome_;
  double dt_;
  std::vector<double> y_;
};

double Logistic(double x);

}  // namespace bblib::evolution
