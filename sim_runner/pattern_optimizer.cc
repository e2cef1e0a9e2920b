#include "sim_runner/pattern_optimizer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "sim_runner/cmaes.h"

namespace bblib::sim {
namespace {

constexpr double kFailedEpd = 10;        // Wh/m, the cap of a cycle that barely moves
constexpr double kSpeedAllowance = 1.1;  // distance counted up to this share of speed x time

// Steps per unit of the grid a parameter is rounded to, by its unit: 1 ms, 0.1 mm, 0.01 deg,
// 0.1 mm (posture, m) and 1e-3 (factors). Rounding as round(v * steps) / steps keeps the
// decimal value exact to print (0.045, not 0.045000000000000005).
double StepsPerUnit(const GaitParameterRange& row) {
  const std::string path = row.path;
  if (path.ends_with("Time")) return 1;
  if (path.ends_with("SwingAmplitude")) return 10;
  if (path.ends_with("BodyLean")) return 100;
  if (path.rfind("posture.", 0) == 0) return 1e4;
  return 1e3;
}

// The searched rows: every row but SpeedX.
std::vector<GaitParameterRange> SearchedRows() {
  std::vector<GaitParameterRange> rows;
  for (const GaitParameterRange& row : GaitParameterRanges())
    if (std::string(row.path) != "walking_speed.SpeedX") rows.push_back(row);
  return rows;
}

Eigen::VectorXd Normalize(const GaitParams& p, const std::vector<GaitParameterRange>& rows) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    x[static_cast<Eigen::Index>(i)] =
        (p.*rows[i].member - rows[i].min) / (rows[i].max - rows[i].min);
  return x;
}

GaitParams Denormalize(const Eigen::VectorXd& x, const GaitParams& base,
                       const std::vector<GaitParameterRange>& rows) {
  GaitParams p = base;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double v = rows[i].min + x[static_cast<Eigen::Index>(i)] * (rows[i].max - rows[i].min);
    const double steps = StepsPerUnit(rows[i]);
    p.*rows[i].member = std::clamp(std::round(v * steps) / steps, rows[i].min, rows[i].max);
  }
  return p;
}

}  // namespace

Result<double> ObjectiveValue(const std::string& objective, const PatternEvaluation& e) {
  if (objective == "epd") {
    // epd at the requested speed: the distance counts up to 110 % of speed x time, so a
    // pattern that outruns the command gains nothing by it (its power still counts).
    if (!e.failure.empty() || e.counted_distance_m <= 0.1) return kFailedEpd;
    return std::min(e.energy_wh / e.counted_distance_m, kFailedEpd);
  }
  return InvalidArgument("unknown objective '" + objective + "' (known: epd)", "/objective");
}

Result<PatternEvaluation> EvaluatePattern(const Course& course, const GaitParams& params,
                                          const OptimizeOptions& options) {
  PatternEvaluation e;
  e.params = params;
  e.params.speed_x_mm_s = options.speed_mm_s;
  SimulationOptions sim_options;
  sim_options.seed = options.seed;
  sim_options.max_time = options.eval_seconds;
  sim_options.source = "optimize";
  FixedChooser chooser({"candidate", e.params});
  Simulation sim(course, sim_options);
  BBLIB_ASSIGN_OR_RETURN(e.run, sim.Run(chooser, nullptr));
  const RunSummary& s = e.run.summary;
  e.distance_m = s.distance_m;
  e.failure = s.failure;
  e.energy_wh = s.energy_wh;
  e.power_w = s.time_s > 0 ? s.energy_wh * 3600 / s.time_s : 0;
  e.speed_mm_s = s.time_s > 0 ? 1000 * s.distance_m / s.time_s : 0;
  e.counted_distance_m =
      options.speed_mm_s > 0
          ? std::min(s.distance_m, kSpeedAllowance * options.speed_mm_s / 1000 * s.time_s)
          : s.distance_m;
  e.epd_wh_m = s.distance_m > 0.1 ? std::min(s.energy_wh / s.distance_m, kFailedEpd) : kFailedEpd;
  BBLIB_ASSIGN_OR_RETURN(e.objective, ObjectiveValue(options.objective, e));
  return e;
}

Result<OptimizeResult> OptimizePattern(const Course& course, const GaitParams& start,
                                       const OptimizeOptions& options) {
  if (!(options.speed_mm_s >= 0 && options.speed_mm_s <= 200))
    return InvalidArgument("--speed must be within [0, 200] mm/s", "/speed");
  if (!(options.eval_seconds > 0)) return InvalidArgument("--eval-seconds must be > 0");
  const std::vector<GaitParameterRange> rows = SearchedRows();
  OptimizeResult out;
  const GaitParams base = Denormalize(Normalize(start, rows), start, rows);
  BBLIB_ASSIGN_OR_RETURN(out.start, EvaluatePattern(course, base, options));
  out.best = out.start;
  const auto n = static_cast<Eigen::Index>(rows.size());
  CmaesOptions cma;
  cma.lambda = options.lambda;
  cma.seed = options.seed;
  cma.max_generations = options.generations;
  cma.lower = Eigen::VectorXd::Zero(n);
  cma.upper = Eigen::VectorXd::Ones(n);
  cma.tol_fun = 1e-4;  // Wh/m: below the simulation's resolution of epd
  BBLIB_ASSIGN_OR_RETURN(Cmaes es, Cmaes::Create(Normalize(base, rows), options.sigma0, cma));
  while (!es.Done()) {
    const std::vector<Eigen::VectorXd>& xs = es.Ask();
    std::vector<Result<PatternEvaluation>> evaluations(
        xs.size(), Status(StatusCode::kInternal, "not evaluated"));
    std::atomic<std::size_t> next{0};
    auto worker = [&]() {
      OdeThreadScope ode;
      for (std::size_t k = next++; k < xs.size(); k = next++)
        evaluations[k] =
            EvaluatePattern(course, Denormalize(es.Repair(xs[k]), base, rows), options);
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < std::max(options.threads, 1); ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    std::vector<double> fitness;
    for (std::size_t k = 0; k < xs.size(); ++k) {
      if (!evaluations[k].ok()) return evaluations[k].status();
      // Repair and penalize (the tutorial's Appendix B): the repaired point's value plus the
      // squared distance the sample lay outside the box.
      fitness.push_back(evaluations[k]->objective + es.Penalty(xs[k]));
      if (evaluations[k]->objective < out.best.objective) out.best = std::move(*evaluations[k]);
    }
    BBLIB_RETURN_IF_ERROR(es.Tell(fitness));
    out.best_per_generation.push_back(out.best.objective);
    if (options.progress) options.progress(es.generation(), es.evaluations(), out.best.objective);
  }
  out.generations = es.generation();
  out.evaluations = es.evaluations() + 1;
  return out;
}

}  // namespace bblib::sim
