#include "sim_runner/cmaes.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace bblib::sim {

Result<Cmaes> Cmaes::Create(const Eigen::VectorXd& x0, double sigma0, CmaesOptions options) {
  if (x0.size() == 0) return InvalidArgument("cmaes: the start point is empty", "/x0");
  if (!x0.allFinite()) return InvalidArgument("cmaes: the start point is not finite", "/x0");
  if (!(sigma0 > 0) || !std::isfinite(sigma0))
    return InvalidArgument("cmaes: sigma0 must be a finite number > 0", "/sigma0");
  if (options.lower.size() != options.upper.size() ||
      (options.lower.size() != 0 && options.lower.size() != x0.size()))
    return InvalidArgument("cmaes: bounds need one lower and one upper value per coordinate",
                           "/bounds");
  if (options.lower.size() != 0 && (options.lower.array() > options.upper.array()).any())
    return InvalidArgument("cmaes: a lower bound exceeds its upper bound", "/bounds");
  if (options.lambda != 0 && options.lambda < 2)
    return InvalidArgument("cmaes: lambda must be at least 2", "/lambda");
  return Cmaes(x0, sigma0, std::move(options));
}

// Default strategy parameters: the tutorial's Table 1 (Appendix A), positive weights only.
Cmaes::Cmaes(const Eigen::VectorXd& x0, double sigma0, CmaesOptions options)
    : options_(std::move(options)), rng_(options_.seed) {
  n_ = static_cast<int>(x0.size());
  const double n = n_;
  // lambda = 4 + floor(3 ln n), mu = floor(lambda / 2)
  lambda_ =
      options_.lambda > 0 ? options_.lambda : 4 + static_cast<int>(std::floor(3 * std::log(n)));
  mu_ = lambda_ / 2;
  // w'_i = ln((lambda + 1) / 2) - ln i, normalized to sum 1; mu_eff = 1 / sum w_i^2
  weights_.resize(mu_);
  for (int i = 0; i < mu_; ++i) weights_[i] = std::log((lambda_ + 1) / 2.0) - std::log(i + 1.0);
  weights_ /= weights_.sum();
  mu_eff_ = 1 / weights_.squaredNorm();
  // c_sigma = (mu_eff + 2) / (n + mu_eff + 5)
  // d_sigma = 1 + 2 max(0, sqrt((mu_eff - 1) / (n + 1)) - 1) + c_sigma
  c_sigma_ = (mu_eff_ + 2) / (n + mu_eff_ + 5);
  d_sigma_ = 1 + 2 * std::max(0.0, std::sqrt((mu_eff_ - 1) / (n + 1)) - 1) + c_sigma_;
  // c_c = (4 + mu_eff / n) / (n + 4 + 2 mu_eff / n)
  c_c_ = (4 + mu_eff_ / n) / (n + 4 + 2 * mu_eff_ / n);
  // c_1 = 2 / ((n + 1.3)^2 + mu_eff)
  // c_mu = min(1 - c_1, 2 (mu_eff - 2 + 1 / mu_eff) / ((n + 2)^2 + mu_eff))
  c_1_ = 2 / ((n + 1.3) * (n + 1.3) + mu_eff_);
  c_mu_ = std::min(1 - c_1_, 2 * (mu_eff_ - 2 + 1 / mu_eff_) / ((n + 2) * (n + 2) + mu_eff_));
  // E|N(0, I)| ~ sqrt(n) (1 - 1 / (4 n) + 1 / (21 n^2))
  chi_n_ = std::sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n));
  mean_ = x0;
  sigma_ = sigma0;
  C_ = Eigen::MatrixXd::Identity(n_, n_);
  B_ = Eigen::MatrixXd::Identity(n_, n_);
  D_ = Eigen::VectorXd::Ones(n_);
  p_sigma_ = Eigen::VectorXd::Zero(n_);
  p_c_ = Eigen::VectorXd::Zero(n_);
  best_x_ = Repair(x0);
  best_f_ = std::numeric_limits<double>::infinity();
}

const std::vector<Eigen::VectorXd>& Cmaes::Ask() {
  population_.assign(lambda_, Eigen::VectorXd(n_));
  steps_.assign(lambda_, Eigen::VectorXd(n_));
  for (int k = 0; k < lambda_; ++k) {
    Eigen::VectorXd z(n_);
    for (int i = 0; i < n_; ++i) z[i] = normal_(rng_);
    steps_[k] = B_ * D_.cwiseProduct(z);          // y_k ~ N(0, C)
    population_[k] = mean_ + sigma_ * steps_[k];  // x_k ~ m + sigma N(0, C)
  }
  return population_;
}

Status Cmaes::Tell(const std::vector<double>& fitness) {
  if (fitness.size() != population_.size() || population_.empty())
    return InvalidArgument("cmaes: one fitness value per sample of the last Ask", "/fitness");
  for (double f : fitness)
    if (!std::isfinite(f))
      return InvalidArgument("cmaes: a fitness value is not finite", "/fitness");
  std::vector<int> order(lambda_);
  std::iota(order.begin(), order.end(), 0);
  // Ties keep sample order, so a run does not depend on the sort's implementation.
  std::stable_sort(order.begin(), order.end(),
                   [&fitness](int a, int b) { return fitness[a] < fitness[b]; });
  evaluations_ += lambda_;
  if (fitness[order[0]] < best_f_) {
    best_f_ = fitness[order[0]];
    best_x_ = Repair(population_[order[0]]);
  }
  history_.push_back(fitness[order[0]]);

  // Selection and recombination: y_w = sum_i w_i y_{i:lambda}, m <- m + sigma y_w (c_m = 1).
  Eigen::VectorXd y_w = Eigen::VectorXd::Zero(n_);
  for (int i = 0; i < mu_; ++i) y_w += weights_[i] * steps_[order[i]];
  mean_ += sigma_ * y_w;

  // Step-size control: p_sigma <- (1 - c_sigma) p_sigma + sqrt(c_sigma (2 - c_sigma) mu_eff)
  // C^-1/2 y_w, with C^-1/2 = B D^-1 B^T; sigma <- sigma exp(c_sigma / d_sigma
  // (|p_sigma| / E|N(0, I)| - 1)).
  const Eigen::VectorXd c_inv_sqrt_y = B_ * (B_.transpose() * y_w).cwiseQuotient(D_);
  p_sigma_ =
      (1 - c_sigma_) * p_sigma_ + std::sqrt(c_sigma_ * (2 - c_sigma_) * mu_eff_) * c_inv_sqrt_y;
  sigma_ *= std::exp(c_sigma_ / d_sigma_ * (p_sigma_.norm() / chi_n_ - 1));

  // Covariance adaptation. h_sigma = 1 if |p_sigma| / sqrt(1 - (1 - c_sigma)^(2 (g + 1)))
  // < (1.4 + 2 / (n + 1)) E|N(0, I)|, else 0;
  // p_c <- (1 - c_c) p_c + h_sigma sqrt(c_c (2 - c_c) mu_eff) y_w;
  // C <- (1 + c_1 delta(h_sigma) - c_1 - c_mu sum w_j) C + c_1 p_c p_c^T
  //      + c_mu sum_i w_i y_{i:lambda} y_{i:lambda}^T, delta(h) = (1 - h) c_c (2 - c_c).
  const double g = generation_ + 1;
  const bool h_sigma = p_sigma_.norm() / std::sqrt(1 - std::pow(1 - c_sigma_, 2 * g)) <
                       (1.4 + 2 / (n_ + 1.0)) * chi_n_;
  p_c_ = (1 - c_c_) * p_c_ + (h_sigma ? std::sqrt(c_c_ * (2 - c_c_) * mu_eff_) : 0.0) * y_w;
  const double delta_h = h_sigma ? 0.0 : c_c_ * (2 - c_c_);
  Eigen::MatrixXd rank_mu = Eigen::MatrixXd::Zero(n_, n_);
  for (int i = 0; i < mu_; ++i)
    rank_mu += weights_[i] * steps_[order[i]] * steps_[order[i]].transpose();
  C_ = (1 + c_1_ * delta_h - c_1_ - c_mu_ * weights_.sum()) * C_ + c_1_ * p_c_ * p_c_.transpose() +
       c_mu_ * rank_mu;
  ++generation_;
  UpdateEigen();
  return Status::Ok();
}

// C = B D^2 B^T (C kept exactly symmetric first).
void Cmaes::UpdateEigen() {
  C_ = (C_ + C_.transpose()) / 2;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C_);
  if (eig.info() != Eigen::Success || eig.eigenvalues().minCoeff() <= 0) {
    degenerate_ = true;
    return;
  }
  B_ = eig.eigenvectors();
  D_ = eig.eigenvalues().cwiseSqrt();
}

bool Cmaes::Done() const {
  if (degenerate_ || generation_ >= options_.max_generations) return true;
  if (sigma_ * D_.maxCoeff() < options_.tol_x) return true;
  const std::size_t window = 10 + static_cast<std::size_t>(std::ceil(30.0 * n_ / lambda_));
  if (history_.size() >= window) {
    const auto first = history_.end() - static_cast<std::ptrdiff_t>(window);
    const auto [lo, hi] = std::minmax_element(first, history_.end());
    if (*hi - *lo < options_.tol_fun) return true;
  }
  return false;
}

Eigen::VectorXd Cmaes::Repair(const Eigen::VectorXd& x) const {
  if (options_.lower.size() == 0) return x;
  return x.cwiseMax(options_.lower).cwiseMin(options_.upper);
}

double Cmaes::Penalty(const Eigen::VectorXd& x) const {
  return options_.penalty_weight * (x - Repair(x)).squaredNorm();
}

}  // namespace bblib::sim
