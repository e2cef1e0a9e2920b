// The CTRNN (evolution/ctrnn.h): the Bagel graph run on the graph evaluator equals a direct
// implementation of eq. 1 on random genomes and sensor sequences; genome ranges, mutation and
// the parameter form.
#include "evolution/ctrnn.h"

#include <gtest/gtest.h>

#include <cmath>

#include "graph/evaluator.h"

namespace bblib::evolution {
namespace {

// Eq. 1 written out independently of DirectCtrnn: Euler step of
// tau_i dy_i/dt = -y_i + sum_j w_ji sigma(y_j + theta_j) + sum_k n_ki s_k.
std::vector<double> ReferenceStep(const CtrnnGenome& g, double dt, std::vector<double>* y,
                                  const std::vector<double>& s) {
  std::vector<double> dy(kNeurons);
  for (int i = 0; i < kNeurons; ++i) {
    double sum = -(*y)[i];
    for (int j = 0; j < kNeurons; ++j) {
      sum += g.w[j * kNeurons + i] / (1 + std::exp(-((*y)[j] + g.theta[j])));
    }
    for (int k = 0; k < g.sensors; ++k) sum += g.n[k * kNeurons + i] * s[k];
    dy[i] = sum / g.tau[i];
  }
  std::vector<double> motors(kNeurons);
  for (int i = 0; i < kNeurons; ++i) {
    (*y)[i] += dt * dy[i];
    motors[i] = 1 / (1 + std::exp(-((*y)[i] + g.theta[i])));
  }
  return motors;
}

TEST(CtrnnTest, GraphEqualsTheUpdateEquationOnRandomGenomes) {
  std::mt19937_64 rng(2009);
  const std::vector<std::string> names = {"touch_lff", "touch_rff", "dist_lff", "dist_rff",
                                          "dist_back", "angle_body_front", "angle_body_rear"};
  for (int trial = 0; trial < 20; ++trial) {
    const int sensors = trial % 2 == 0 ? 5 : 7;
    const double dt = trial < 10 ? 0.01 : 0.0005;
    CtrnnGenome g = RandomGenome(sensors, &rng);
    std::vector<std::string> used(names.begin(), names.begin() + sensors);
    auto evaluator = GraphEvaluator::Create(BuildCtrnnGraph(g, used, dt));
    ASSERT_TRUE(evaluator.ok()) << evaluator.status().ToString();
    DirectCtrnn direct(g, dt);
    std::vector<double> y(kNeurons, 0.0);
    std::uniform_real_distribution<double> value(0, 1);
    double largest = 0;
    for (int step = 0; step < 300; ++step) {
      std::vector<double> s(sensors);
      NamedValues inputs;
      for (int k = 0; k < sensors; ++k) {
        s[k] = k < 2 ? (value(rng) < 0.5 ? 0 : 1) : value(rng);
        inputs[used[k]] = s[k];
      }
      auto out = evaluator->Step(inputs);
      ASSERT_TRUE(out.ok());
      std::vector<double> expected = ReferenceStep(g, dt, &y, s);
      std::vector<double> fast = direct.Step(s);
      for (int i = 0; i < kNeurons; ++i) {
        const double graph_value = out->at("motor" + std::to_string(i));
        ASSERT_NEAR(graph_value, expected[i], 1e-9) << "trial " << trial << " step " << step;
        ASSERT_NEAR(fast[i], expected[i], 1e-12);
        largest = std::max(largest, std::abs(y[i]));
      }
    }
    EXPECT_GT(largest, 0.1) << "the network should move away from y = 0";
  }
}

TEST(CtrnnTest, RandomGenomesAndMutationsStayInTheirRanges) {
  std::mt19937_64 rng(5);
  CtrnnGenome g = RandomGenome(5, &rng);
  EXPECT_EQ(g.Size(), 120);  // 8 + 64 + 8 + 5 * 8, as the paper counts
  long changed_total = 0;
  const int trials = 2000;
  for (int t = 0; t < trials; ++t) {
    int changed = 0;
    CtrnnGenome c = Mutate(g, 10.0 / 120.0, &rng, &changed);
    changed_total += changed;
    int differ = 0;
    for (int v = 0; v < c.Size(); ++v) {
      double lo, hi;
      c.Range(v, &lo, &hi);
      ASSERT_GE(c.At(v), lo);
      ASSERT_LE(c.At(v), hi);
      differ += c.At(v) != g.At(v);
    }
    ASSERT_EQ(differ, changed);
  }
  // On average 10 replaced values (binomial(120, 10/120)): mean within 0.3 of 10.
  EXPECT_NEAR(static_cast<double>(changed_total) / trials, 10.0, 0.3);
  double lo, hi;
  g.Range(0, &lo, &hi);
  EXPECT_EQ(lo, 0.1);
  EXPECT_EQ(hi, 0.5);
  g.Range(kNeurons + kNeurons * kNeurons, &lo, &hi);  // theta
  EXPECT_EQ(lo, -1);
  EXPECT_EQ(hi, 1);
}

TEST(CtrnnTest, GenomeParametersRoundTripAndRefuseOutOfRange) {
  std::mt19937_64 rng(11);
  const std::vector<std::string> names = {"a", "b", "c", "d", "e"};
  CtrnnGenome g = RandomGenome(5, &rng);
  ParameterMap p = GenomeParameters(g, names);
  EXPECT_EQ(p.size(), 120u);
  auto back = GenomeFromParameters(p, names);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(*back, g);
  p["ctrnn.tau.3"] = 0.05;
  EXPECT_FALSE(GenomeFromParameters(p, names).ok());
  p.erase("ctrnn.tau.3");
  EXPECT_FALSE(GenomeFromParameters(p, names).ok());
}

}  // namespace
}  // namespace bblib::evolution
