// The configurations a query has evaluated exactly, and the pruning threshold they imply
// (query/retrieve.cc). Internal to query/; a plain value, one per query.
#pragma once

#include <algorithm>
#include <cstddef>
#include <functional>
#include <limits>
#include <vector>

#include "query/exact.h"

namespace bblib::query {

// Holds every configuration result added (compacting those that can no longer rank) and the
// k best similarities among those not rejected.
class Pool {
 public:
  Pool(int k, double min_relative) : k_(static_cast<std::size_t>(k)), min_relative_(min_relative) {}

  // A lower bound of the Sim of the last candidate the answer will return: the current k-th
  // survivor's Sim, and min_relative_similarity times the best survivor's (SPEC section 4
  // step 7). Configurations with Sim < threshold - kRankTie rank below every candidate.
  double threshold() const { return threshold_; }

  void Add(const ConfigResult& result) {
    results_.push_back(result);
    if (!result.rejected) {
      best_ = std::max(best_, result.similarity);
      auto at = std::lower_bound(top_.begin(), top_.end(), result.similarity, std::greater<>());
      top_.insert(at, result.similarity);
      if (top_.size() > k_) top_.pop_back();
      double kth = top_.size() == k_ ? top_.back() : -std::numeric_limits<double>::infinity();
      threshold_ = std::max(kth, min_relative_ * best_);
    }
    if (results_.size() > 4 * k_ + 4096) Compact();
  }

  std::vector<ConfigResult> Take() {
    Compact();
    return std::move(results_);
  }

 private:
  void Compact() {
    double cut = threshold_ - kRankTie;
    std::erase_if(results_, [cut](const ConfigResult& r) { return r.similarity < cut; });
  }

  std::size_t k_;
  double min_relative_;
  double best_ = -std::numeric_limits<double>::infinity();
  double threshold_ = -std::numeric_limits<double>::infinity();
  std::vector<double> top_;  // the best survivors' Sim, descending, at most k
  std::vector<ConfigResult> results_;
};

}  // namespace bblib::query
