#include "sim_runner/bench.h"

#include <time.h>

#include <algorithm>
#include <chrono>

#include "sim_runner/robot_controller.h"

namespace bblib::sim {
namespace {

// CPU time of the calling thread (s): the cost on one core, whatever else the machine runs.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The bare world: the same robot on the same terrain, servos holding the start pose, stepped.
double BareRun(const Course& course, const Decision& gait, double sim_seconds,
               const SimulationOptions& options) {
  PhysicsWorld world(course, options.physics);
  RobotController controller(options.geometry, gait.params);
  const Eigen::Vector2d start = course.path.front();
  const double z0 = world.terrain().HeightAt(start.x(), start.y()) + gait.params.body_height_m +
                    0.005;
  world.SpawnRobot(options.geometry, options.servo, {start.x(), start.y(), z0},
                   course.StartYaw(), controller.InitialPose());
  const double t0 = ThreadCpuSeconds();
  const long steps = static_cast<long>(sim_seconds / options.physics.step);
  for (long i = 0; i < steps; ++i) world.Step();
  return ThreadCpuSeconds() - t0;
}

}  // namespace

Result<BenchResult> RunBench(const Course& course, const Decision& gait, double sim_seconds,
                             int rounds, const SimulationOptions& options) {
  BenchResult r;
  r.sim_seconds = sim_seconds;
  r.step = options.physics.step;
  r.iterations = options.physics.iterations;
  r.bare_wall = r.full_wall = 1e30;
  SimulationOptions full = options;
  full.max_time = sim_seconds;
  full.stuck_time = 1e9;  // the bench measures speed, it does not stop on a stall
  for (int i = 0; i < std::max(rounds, 1); ++i) {
    r.bare_wall = std::min(r.bare_wall, BareRun(course, gait, sim_seconds, options));
    FixedChooser chooser(gait);
    Simulation sim(course, full);
    const double t0 = ThreadCpuSeconds();
    Result<RunResult> run = sim.Run(chooser, nullptr);
    if (!run.ok()) return run.status();
    // A run that ends early (a failure, the path's end) is scaled by the time it simulated.
    const double wall =
        (ThreadCpuSeconds() - t0) * sim_seconds / std::max(run->summary.time_s, 1e-6);
    r.full_wall = std::min(r.full_wall, wall);
  }
  r.bare_rtf = sim_seconds / r.bare_wall;
  r.full_rtf = sim_seconds / r.full_wall;
  r.ratio = r.full_rtf / r.bare_rtf;
  return r;
}

}  // namespace bblib::sim
