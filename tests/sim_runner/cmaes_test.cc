// CMA-ES on known functions: the sphere and Rosenbrock's function converge to their minimum
// from a distant start (fixed seeds), a run is repeatable for its seed, a bounded problem ends
// on its bound, and bad input is refused.
#include "sim_runner/cmaes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace bblib::sim {
namespace {

using Function = std::function<double(const Eigen::VectorXd&)>;

double Sphere(const Eigen::VectorXd& x) { return x.squaredNorm(); }

// f(x) = sum_i 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2, minimum 0 at (1, ..., 1).
double Rosenbrock(const Eigen::VectorXd& x) {
  double f = 0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i)
    f += 100 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1 - x[i], 2);
  return f;
}

Cmaes Minimize(const Function& f, const Eigen::VectorXd& x0, double sigma0, CmaesOptions o) {
  Result<Cmaes> created = Cmaes::Create(x0, sigma0, std::move(o));
  EXPECT_TRUE(created.ok()) << created.status().ToString();
  Cmaes es = std::move(*created);
  while (!es.Done()) {
    std::vector<double> values;
    for (const Eigen::VectorXd& x : es.Ask()) values.push_back(f(es.Repair(x)) + es.Penalty(x));
    EXPECT_TRUE(es.Tell(values).ok());
  }
  return es;
}

TEST(CmaesTest, SphereConvergesToTheOrigin) {
  const Cmaes es = Minimize(Sphere, Eigen::VectorXd::Constant(8, 3.0), 1.0, {.seed = 7});
  EXPECT_LT(es.best_f(), 1e-10);
  EXPECT_LT(es.best_x().norm(), 1e-5);
  EXPECT_EQ(es.lambda(), 4 + static_cast<int>(std::floor(3 * std::log(8.0))));
  // The step size adapts: a linear convergence needs far fewer than the generation cap.
  EXPECT_LT(es.generation(), 400);
}

TEST(CmaesTest, RosenbrockConvergesThroughItsCurvedValley) {
  const Cmaes es = Minimize(Rosenbrock, Eigen::VectorXd::Zero(6), 0.5, {.seed = 3});
  EXPECT_LT(es.best_f(), 1e-8);
  EXPECT_LT((es.best_x() - Eigen::VectorXd::Ones(6)).norm(), 1e-3);
}

TEST(CmaesTest, ASeedGivesTheSameRunAnotherSeedAnotherOne) {
  auto run = [](std::uint64_t seed) {
    return Minimize(Rosenbrock, Eigen::VectorXd::Zero(4), 0.5,
                    {.seed = seed, .max_generations = 60});
  };
  const Cmaes a = run(11), b = run(11), c = run(12);
  EXPECT_EQ(a.best_f(), b.best_f());
  EXPECT_EQ(a.best_x(), b.best_x());
  EXPECT_EQ(a.mean(), b.mean());
  EXPECT_NE(a.best_x(), c.best_x());
}

TEST(CmaesTest, ABoundedMinimumEndsOnTheBound) {
  // min sum (x_i - 2)^2 over [0, 1]^3 is at (1, 1, 1): the repaired points reach the bound.
  auto f = [](const Eigen::VectorXd& x) { return (x.array() - 2).square().sum(); };
  const Cmaes es = Minimize(f, Eigen::VectorXd::Constant(3, 0.5), 0.2,
                            {.seed = 5,
                             .max_generations = 300,
                             .lower = Eigen::VectorXd::Zero(3),
                             .upper = Eigen::VectorXd::Ones(3)});
  EXPECT_NEAR(es.best_f(), 3.0, 1e-6);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(es.best_x()[i], 1.0);
    EXPECT_GT(es.best_x()[i], 1 - 1e-6);
  }
}

TEST(CmaesTest, BadInputIsRefused) {
  EXPECT_FALSE(Cmaes::Create(Eigen::VectorXd(), 1, {}).ok());
  EXPECT_FALSE(Cmaes::Create(Eigen::VectorXd::Zero(2), 0, {}).ok());
  EXPECT_FALSE(Cmaes::Create(Eigen::VectorXd::Zero(2), NAN, {}).ok());
  EXPECT_FALSE(Cmaes::Create(Eigen::VectorXd::Zero(2), 1,
                             {.lower = Eigen::VectorXd::Zero(3), .upper = Eigen::VectorXd::Ones(3)})
                   .ok());
  EXPECT_FALSE(Cmaes::Create(Eigen::VectorXd::Zero(2), 1,
                             {.lower = Eigen::VectorXd::Ones(2), .upper = Eigen::VectorXd::Zero(2)})
                   .ok());
  Result<Cmaes> es = Cmaes::Create(Eigen::VectorXd::Zero(2), 1, {});
  ASSERT_TRUE(es.ok());
  es->Ask();
  EXPECT_FALSE(es->Tell({1.0}).ok()) << "one value per sample";
  std::vector<double> values(static_cast<std::size_t>(es->lambda()), 1.0);
  values[0] = NAN;
  const Status s = es->Tell(values);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(es->generation(), 0) << "a refused Tell changes nothing";
}

}  // namespace
}  // namespace bblib::sim
