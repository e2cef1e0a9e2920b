// CMA-ES, the covariance matrix adaptation evolution strategy with the standard
// (mu/mu_w, lambda) recombination, cumulative step-size adaptation and rank-one plus rank-mu
// covariance update, as given in N. Hansen, "The CMA Evolution Strategy: A Tutorial"
// (arXiv:1604.00772, 2016/2023), Appendix A (the default parameters of its Table 1). Written on
// Eigen (no CMA-ES library is packaged); used by `bblib-sim optimize` over the walking-pattern
// parameters.
//
// Usage: ask for a population, evaluate it (in any order, in parallel if you like), tell the
// fitness values (smaller is better), repeat until Done(). Box bounds are handled by the
// tutorial's simplest scheme (its Appendix B, "repair and penalize"): Repair() maps a sample onto
// the box, the caller evaluates the repaired point and adds Penalty() of the sample.
//
//   Cmaes es(x0, 0.3, {.seed = 1});
//   while (!es.Done()) {
//     const std::vector<Eigen::VectorXd>& xs = es.Ask();
//     std::vector<double> f;
//     for (const auto& x : xs) f.push_back(Objective(x));
//     es.Tell(f);
//   }
//   es.best_x(), es.best_f();
//
// Deterministic for a given seed (std::mt19937_64 with std::normal_distribution). Not
// thread-safe: one thread calls Ask and Tell. Bad input (empty x0, sigma <= 0, bounds of another
// size, lower > upper, non-finite fitness) is refused with a Status, not thrown.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "core/status.h"

namespace bblib::sim {

struct CmaesOptions {
  int lambda = 0;  // population size; 0: 4 + floor(3 ln n)
  std::uint64_t seed = 1;
  int max_generations = 1000;
  double tol_x = 1e-11;    // stop when sigma * sqrt(max eig C) falls below
  double tol_fun = 1e-12;  // stop when the best values of 10 + 30 n / lambda generations lie within
  Eigen::VectorXd lower{}, upper{};  // empty: unbounded; else one bound per coordinate
  double penalty_weight = 1e4;       // Penalty() = weight * |x - Repair(x)|^2
};

class Cmaes {
 public:
  static Result<Cmaes> Create(const Eigen::VectorXd& x0, double sigma0, CmaesOptions options);

  // Samples the next population x_k = m + sigma B D z_k, z_k ~ N(0, I).
  const std::vector<Eigen::VectorXd>& Ask();
  // Fitness of each sample of the last Ask (same order); updates mean, paths, sigma and C.
  Status Tell(const std::vector<double>& fitness);
  bool Done() const;

  Eigen::VectorXd Repair(const Eigen::VectorXd& x) const;  // clamped into the bounds
  double Penalty(const Eigen::VectorXd& x) const;

  const Eigen::VectorXd& mean() const { return mean_; }
  double sigma() const { return sigma_; }
  int generation() const { return generation_; }
  int lambda() const { return lambda_; }
  int evaluations() const { return evaluations_; }
  const Eigen::VectorXd& best_x() const { return best_x_; }  // the best sample told, repaired
  double best_f() const { return best_f_; }

 private:
  Cmaes(const Eigen::VectorXd& x0, double sigma0, CmaesOptions options);
  void UpdateEigen();

  CmaesOptions options_;
  int n_, lambda_, mu_;
  Eigen::VectorXd weights_;  // w_1..w_mu, positive, summing to 1
  double mu_eff_, c_sigma_, d_sigma_, c_c_, c_1_, c_mu_, chi_n_;
  Eigen::VectorXd mean_;
  double sigma_;
  Eigen::MatrixXd C_, B_;
  Eigen::VectorXd D_;  // square roots of C's eigenvalues
  Eigen::VectorXd p_sigma_, p_c_;
  std::vector<Eigen::VectorXd> population_, steps_;  // x_k and y_k = (x_k - m) / sigma
  std::vector<double> history_;                      // best fitness per generation
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  int generation_ = 0, evaluations_ = 0;
  Eigen::VectorXd best_x_;
  double best_f_;
  bool degenerate_ = false;  // C lost positive definiteness
};

}  // namespace bblib::sim
