#include "evolution/shaping.h"

#include <time.h>

#include <random>

namespace bblib::evolution {

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

Result<ShapingResult> RunShaping(const TaskSetup& task, const ShapingOptions& o) {
  const double cpu_start = ThreadCpuSeconds();
  std::mt19937_64 rng(o.seed);
  ShapingResult out;
  out.start_distance = task.start_distance;
  double distance = task.start_distance;
  int steps = o.initial_steps;
  bool ever_succeeded = false;
  auto evaluate = [&](const CtrnnGenome& g, double d) -> Result<EpisodeResult> {
    ++out.evaluations;
    EpisodeOptions e;
    e.distance = d;
    e.steps = steps;
    return RunEpisode(g, task, e);
  };
  CtrnnGenome parent = RandomGenome(static_cast<int>(task.sensors.size()), &rng);
  BBLIB_ASSIGN_OR_RETURN(EpisodeResult p, evaluate(parent, distance));
  // While the parent succeeds, harden (Fig. 2 lines 10-12).
  auto harden = [&]() -> Status {
    while (p.success && distance <= o.max_distance) {
      ever_succeeded = true;
      out.last_success_distance = distance;
      ++out.hardenings;
      // start + n * 1 cm, not a running sum (which would drift: 0.11999999999999998).
      distance = task.start_distance + out.hardenings * o.harden_distance;
      BBLIB_ASSIGN_OR_RETURN(p, evaluate(parent, distance));
    }
    return Status::Ok();
  };
  BBLIB_RETURN_IF_ERROR(harden());
  long since_success = 0;
  while (distance <= o.max_distance && ThreadCpuSeconds() - cpu_start < o.cpu_budget_seconds &&
         (o.max_generations < 0 || out.generations < o.max_generations)) {
    ++out.generations;
    CtrnnGenome child = Mutate(parent, task.mutation_rate, &rng);
    BBLIB_ASSIGN_OR_RETURN(EpisodeResult c, evaluate(child, distance));
    GenerationRecord rec;
    rec.generation = out.generations;
    rec.parent_fitness = p.fitness;
    rec.child_fitness = c.fitness;
    rec.child_success = c.success;
    rec.distance = distance;
    rec.steps = steps;
    bool accept = c.fitness >= p.fitness;
    if (accept && ever_succeeded && !c.success) {
      // PreviousSuccess (Fig. 2 lines 25-29): the child in the environment one step back (the
      // last distance succeeded at).
      BBLIB_ASSIGN_OR_RETURN(EpisodeResult back, evaluate(child, out.last_success_distance));
      rec.child_previous_success = back.success;
      accept = back.success;
    }
    rec.accepted = accept;
    if (accept) {
      parent = std::move(child);
      p = c;
    }
    if (o.keep_log) out.log.push_back(rec);
    ++since_success;
    if (p.success) {
      since_success = 0;
      BBLIB_RETURN_IF_ERROR(harden());
    } else if (since_success >= o.failure_generations) {
      // Failure (lines 15-18): ease, re-evaluate, and harden if the parent now succeeds.
      steps += o.ease_steps;
      ++out.easings;
      since_success = 0;
      BBLIB_ASSIGN_OR_RETURN(p, evaluate(parent, distance));
      BBLIB_RETURN_IF_ERROR(harden());
    }
  }
  out.best = parent;
  out.final_distance = distance;
  out.eval_steps = steps;
  EpisodeOptions metric;
  metric.distance = ever_succeeded ? out.last_success_distance : distance;
  metric.steps = steps;
  metric.stop_at_grasp = ever_succeeded;
  BBLIB_ASSIGN_OR_RETURN(EpisodeResult m, RunEpisode(parent, task, metric));
  out.specialization = m.TouchShare();
  out.specialization_measured = ever_succeeded && m.grasped;
  out.cpu_seconds = ThreadCpuSeconds() - cpu_start;
  return out;
}

}  // namespace bblib::evolution
