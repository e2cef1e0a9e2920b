#include "evolution/ctrnn.h"

#include <cmath>

#include "graph/node_functions.h"

namespace bblib::evolution {
namespace {

constexpr int kN = kNeurons;
constexpr int kW0 = kN;                // first w value in the flat genome
constexpr int kTheta0 = kN + kN * kN;  // first theta value
constexpr int kN0 = 2 * kN + kN * kN;  // first n value

double Uniform(double lo, double hi, std::mt19937_64* rng) {
  return std::uniform_real_distribution<double>(lo, hi)(*rng);
}

std::string Index(int i) { return std::to_string(i); }

}  // namespace

double Logistic(double x) { return 1 / (1 + std::exp(-x)); }

double& CtrnnGenome::At(int v) {
  if (v < kW0) return tau[static_cast<std::size_t>(v)];
  if (v < kTheta0) return w[static_cast<std::size_t>(v - kW0)];
  if (v < kN0) return theta[static_cast<std::size_t>(v - kTheta0)];
  return n[static_cast<std::size_t>(v - kN0)];
}

double CtrnnGenome::At(int v) const { return const_cast<CtrnnGenome*>(this)->At(v); }

void CtrnnGenome::Range(int v, double* lo, double* hi) const {
  if (v < kW0) {
    *lo = kTauMin, *hi = kTauMax;
  } else if (v >= kTheta0 && v < kN0) {
    *lo = -kThetaMax, *hi = kThetaMax;
  } else {
    *lo = -kWeightMax, *hi = kWeightMax;
  }
}

CtrnnGenome RandomGenome(int sensors, std::mt19937_64* rng) {
  CtrnnGenome g;
  g.sensors = sensors;
  g.tau.resize(kN);
  g.w.resize(kN * kN);
  g.theta.resize(kN);
  g.n.resize(static_cast<std::size_t>(sensors * kN));
  for (int v = 0; v < g.Size(); ++v) {
    double lo, hi;
    g.Range(v, &lo, &hi);
    g.At(v) = Uniform(lo, hi, rng);
  }
  return g;
}

CtrnnGenome Mutate(const CtrnnGenome& parent, double p, std::mt19937_64* rng, int* changed) {
  CtrnnGenome child = parent;
  std::bernoulli_distribution mutate(p);
  int count = 0;
  for (int v = 0; v < child.Size(); ++v) {
    if (!mutate(*rng)) continue;
    double lo, hi;
    child.Range(v, &lo, &hi);
    child.At(v) = Uniform(lo, hi, rng);
    ++count;
  }
  if (changed != nullptr) *changed = count;
  return child;
}

ParameterMap GenomeParameters(const CtrnnGenome& g, const std::vector<std::string>& sensors) {
  ParameterMap p;
  for (int i = 0; i < kN; ++i) {
    p["ctrnn.tau." + Index(i)] = g.tau[i];
    p["ctrnn.theta." + Index(i)] = g.theta[i];
    for (int j = 0; j < kN; ++j) p["ctrnn.w." + Index(j) + "." + Index(i)] = g.w[j * kN + i];
    for (int k = 0; k < g.sensors; ++k) {
      p["ctrnn.n." + sensors[static_cast<std::size_t>(k)] + "." + Index(i)] = g.n[k * kN + i];
    }
  }
  return p;
}

Result<CtrnnGenome> GenomeFromParameters(const ParameterMap& parameters,
                                         const std::vector<std::string>& sensors) {
  CtrnnGenome g;
  g.sensors = static_cast<int>(sensors.size());
  g.tau.resize(kN);
  g.w.resize(kN * kN);
  g.theta.resize(kN);
  g.n.resize(sensors.size() * kN);
  ParameterMap expected = GenomeParameters(g, sensors);  // the paths, in the same scheme
  if (parameters.size() != expected.size()) {
    return Unprocessable("a CTRNN genome has " + std::to_string(expected.size()) +
                         " parameters, not " + std::to_string(parameters.size()));
  }
  for (int v = 0; v < g.Size(); ++v) {
    g.At(v) = 1e300;  // marks unset
  }
  for (int i = 0; i < kN; ++i) {
    auto get = [&](const std::string& path, double* out) -> Status {
      auto it = parameters.find(path);
      if (it == parameters.end()) return Unprocessable("missing " + path, "/parameters/" + path);
      *out = it->second;
      return Status::Ok();
    };
    BBLIB_RETURN_IF_ERROR(get("ctrnn.tau." + Index(i), &g.tau[i]));
    BBLIB_RETURN_IF_ERROR(get("ctrnn.theta." + Index(i), &g.theta[i]));
    for (int j = 0; j < kN; ++j) {
      BBLIB_RETURN_IF_ERROR(get("ctrnn.w." + Index(j) + "." + Index(i), &g.w[j * kN + i]));
    }
    for (int k = 0; k < g.sensors; ++k) {
      BBLIB_RETURN_IF_ERROR(
          get("ctrnn.n." + sensors[static_cast<std::size_t>(k)] + "." + Index(i), &g.n[k * kN + i]));
    }
  }
  for (int v = 0; v < g.Size(); ++v) {
    double lo, hi;
    g.Range(v, &lo, &hi);
    if (!(g.At(v) >= lo && g.At(v) <= hi)) {
      return Unprocessable("CTRNN value " + std::to_string(v) + " is outside its range");
    }
  }
  return g;
}

Graph BuildCtrnnGraph(const CtrnnGenome& g, const std::vector<std::string>& sensors, double dt) {
  // Node ids: sensors 1..S, sigma 100+i, y 200+i, motor_sigma 300+i, motor 400+i.
  const double k = kSigmoidSlope;
  Graph graph;
  for (int s = 0; s < g.sensors; ++s) {
    graph.nodes.push_back({1 + s, sensors[static_cast<std::size_t>(s)], "INPUT", {}, {"out1"}, ""});
  }
  for (int i = 0; i < kN; ++i) {
    // sigma(y_j(t) + theta_j) = FSIGMOID((y + theta) / k): bias theta/k, edge weight 1/k.
    graph.nodes.push_back(
        {100 + i, "sigma" + Index(i), "FSIGMOID", {{"in1", g.theta[i] / k, 0, MergeType::kSum}},
         {"out1"}, ""});
    graph.nodes.push_back({200 + i, "y" + Index(i), "PIPE", {{"in1", 0, 0, MergeType::kSum}},
                           {"out1"}, ""});
    graph.nodes.push_back({300 + i, "motor_sigma" + Index(i), "FSIGMOID",
                           {{"in1", g.theta[i] / k, 0, MergeType::kSum}}, {"out1"}, ""});
    graph.nodes.push_back(
        {400 + i, "motor" + Index(i), "OUTPUT", {{"in1", 0, 0, MergeType::kSum}}, {}, ""});
  }
  for (int i = 0; i < kN; ++i) {
    const double rate = dt / g.tau[i];
    graph.edges.push_back({200 + i, 0, 100 + i, 0, 1 / k, true});       // y_i(t) -> sigma_i
    graph.edges.push_back({200 + i, 0, 200 + i, 0, 1 - rate, true});    // y_i(t) (1 - dt/tau)
    for (int j = 0; j < kN; ++j) {
      graph.edges.push_back({100 + j, 0, 200 + i, 0, rate * g.w[j * kN + i], false});
    }
    for (int s = 0; s < g.sensors; ++s) {
      graph.edges.push_back({1 + s, 0, 200 + i, 0, rate * g.n[s * kN + i], false});
    }
    graph.edges.push_back({200 + i, 0, 300 + i, 0, 1 / k, false});  // y_i(t+1) -> motor sigma
    graph.edges.push_back({300 + i, 0, 400 + i, 0, 1, false});
  }
  graph.Canonicalize();
  return graph;
}

DirectCtrnn::DirectCtrnn(CtrnnGenome genome, double dt)
    : genome_(std::move(genome)), dt_(dt), y_(kN, 0.0) {}

std::vector<double> DirectCtrnn::Step(const std::vector<double>& s) {
  std::vector<double> sigma(kN);
  for (int j = 0; j < kN; ++j) sigma[j] = Logistic(y_[j] + genome_.theta[j]);
  std::vector<double> next(kN);
  for (int i = 0; i < kN; ++i) {
    double input = 0;
    for (int j = 0; j < kN; ++j) input += genome_.w[j * kN + i] * sigma[j];
    for (int k = 0; k < genome_.sensors; ++k) input += genome_.n[k * kN + i] * s[k];
    next[i] = y_[i] + dt_ / genome_.tau[i] * (-y_[i] + input);
  }
  y_ = next;
  std::vector<double> motors(kN);
  for (int i = 0; i < kN; ++i) motors[i] = Logistic(y_[i] + genome_.theta[i]);
  return motors;
}

}  // namespace bblib::evolution
