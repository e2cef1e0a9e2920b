#include "sim_runner/simulation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "sim_runner/grid_map.h"
#include "sim_runner/robot_controller.h"

namespace bblib::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180;
constexpr int kControlDivider = 10;  // follower and checks every 10 physics steps
constexpr int kStateSamplesPerCycle = 4;

std::string ExperienceId(const std::string& source, std::uint64_t seed, int cycle) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "-s%llu-%06d", static_cast<unsigned long long>(seed), cycle);
  return source + buffer;
}

// Score of a value between a worst (0 %) and a best (100 %) bound, linear in between.
double Score(double value, double worst, double best) {
  return 100 * std::clamp((value - worst) / (best - worst), 0.0, 1.0);
}

// Watches the body for the failures of SPEC section 8.
struct FailureDetector {
  const SimulationOptions& options;
  const Course& course;
  double belly_since = -1;
  double best_progress = 0, best_progress_t = 0;

  // Empty while all is well, else the failure's name.
  std::string Check(const Hexapod& robot, double progress, double t) {
    const Eigen::Vector3d p = robot.BodyPosition();
    if (robot.BodyRotation()(2, 2) < std::cos(options.tip_angle_deg * kDeg)) return "tipped_over";
    if (robot.BodyContact()) {
      if (belly_since < 0) belly_since = t;
      if (t - belly_since >= options.fallen_contact_s) return "fallen";
    } else {
      belly_since = -1;
    }
    if (p.x() < course.min_x || p.x() > course.max_x || p.y() < course.min_y ||
        p.y() > course.max_y)
      return "out_of_map";
    if (progress > best_progress + 0.05) best_progress = progress, best_progress_t = t;
    if (t - best_progress_t > options.stuck_time) return "stuck";
    return "";
  }
};

}  // namespace

Simulation::Simulation(Course course, SimulationOptions options)
    : course_(std::move(course)), options_(std::move(options)) {}

Result<RunResult> Simulation::Run(ConfigurationChooser& chooser, ExperienceSink* sink) {
  RunResult out;
  PhysicsWorld world(course_, options_.physics);
  TrajectoryFollower follower(course_.path, chooser.Follower());
  GridMap map([&world](double x, double y) { return world.terrain().HeightAt(x, y); }, 0.08,
              options_.map_noise, options_.seed);
  const double dt = options_.physics.step;
  const Eigen::Vector2d start = course_.path.front();
  const double yaw0 = course_.StartYaw();

  // The first decision, from the features under the start pose.
  auto features_now = [&](const Hexapod* robot, const MotionCommand& cmd, double period) {
    const Eigen::Vector2d pos = robot ? robot->BodyPosition().head<2>() : start;
    const double yaw = robot ? robot->Yaw() : yaw0;
    const double speed = std::hypot(cmd.vx_mm_s, cmd.vy_mm_s) / 1000;
    const double heading = speed > 1e-3 ? yaw + std::atan2(cmd.vy_mm_s, cmd.vx_mm_s) : yaw;
    const Roi roi = ExtractRoi(map, pos, heading, speed * period);
    double roll = 0, pitch = 0;
    if (robot != nullptr) {
      const Eigen::Matrix3d rel =
          Eigen::AngleAxisd(-heading, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
          robot->BodyRotation();
      pitch = -std::asin(std::clamp(rel(2, 0), -1.0, 1.0));
      roll = std::atan2(rel(2, 1), rel(2, 2));
    }
    return std::pair{roi, std::pair{roll, pitch}};
  };
  CycleContext context;
  {
    auto [roi, rp] = features_now(nullptr, {}, 0);
    context.ahead = ComputeTerrainFeatures(roi, 0, 0);
  }
  Decision decision = chooser.Choose(context);
  auto config_index = [&out](const std::string& name) {
    auto it = std::find(out.configurations.begin(), out.configurations.end(), name);
    if (it != out.configurations.end()) return static_cast<int>(it - out.configurations.begin());
    out.configurations.push_back(name);
    return static_cast<int>(out.configurations.size() - 1);
  };
  int current_config = config_index(decision.name);

  RobotController controller(options_.geometry, decision.params);
  const double z0 =
      world.terrain().HeightAt(start.x(), start.y()) + decision.params.body_height_m + 0.005;
  Hexapod& robot = world.SpawnRobot(options_.geometry, options_.servo, {start.x(), start.y(), z0},
                                    yaw0, controller.InitialPose());
  FailureDetector detector{options_, course_};
  CycleMeter meter;
  meter.Begin(robot, 0);
  MotionCommand command;
  std::string failure;
  double next_state = 0, next_track = 0, next_progress = 1;
  double distance_sum = 0, dsa_sum = 0, energy = 0, travel = 0, run_energy_j = 0;
  int distance_samples = 0;
  long step = 0;
  double t = 0;

  auto sample_state = [&]() {
    auto [roi, rp] = features_now(&robot, command, controller.gait().Period());
    // The posture's lean is the controller's, not the ground's: take it out of the pitch.
    meter.AddState(ComputeTerrainFeatures(
        roi, rp.first, rp.second + controller.gait().params().body_lean_deg * kDeg));
  };
  auto finish_cycle = [&](bool failed) -> Status {
    ExperienceRecord r;
    r.result = meter.End(robot, controller.gait(), t);
    r.cycle = static_cast<int>(out.cycles.size());
    r.experience_id = ExperienceId(
        options_.id_prefix.empty() ? options_.source : options_.id_prefix, options_.seed, r.cycle);
    r.configuration = decision.name;
    r.params = decision.params;
    r.setup = options_.setup;
    r.source = options_.source;
    r.failure = failed;
    r.failure_reason = failure;
    r.t = t;
    r.progress = follower.progress();
    dsa_sum += r.result.mean[kDsa];
    energy += r.result.mean[kPower] * r.result.duration;
    travel += r.result.travel;
    out.cycles.push_back(r);
    return sink != nullptr ? sink->Write(r) : Status::Ok();
  };

  sample_state();
  while (t < options_.max_time) {
    if (step % kControlDivider == 0) {
      const Eigen::Vector3d p = robot.BodyPosition();
      command = follower.Update(p.head<2>(), robot.Yaw(), decision.params.speed_x_mm_s);
      distance_sum += follower.distance_to_path();
      ++distance_samples;
    }
    const bool cycle_ended = controller.Update(dt, command, &robot);
    world.Step();
    ++step;
    t = world.time();
    const double power = options_.power.Power(robot);
    meter.Step(robot, power, dt, t);
    run_energy_j += power * dt;
    if (t >= next_state) {
      sample_state();
      next_state = t + controller.gait().Period() / kStateSamplesPerCycle;
    }
    if (t >= next_track) {
      const Eigen::Vector3d p = robot.BodyPosition();
      out.track.push_back({p.x(), p.y(), t, current_config});
      next_track = t + 0.2;
    }
    if (step % kControlDivider == 0) failure = detector.Check(robot, follower.progress(), t);
    if (!failure.empty()) {
      BBLIB_RETURN_IF_ERROR(finish_cycle(true));
      out.has_failure_point = true;
      out.failure_point = robot.BodyPosition().head<2>();
      break;
    }
    if (cycle_ended) {
      BBLIB_RETURN_IF_ERROR(finish_cycle(false));
      context.cycle = static_cast<int>(out.cycles.size());
      context.t = t;
      context.progress = follower.progress();
      context.last = &out.cycles.back().result;
      context.command = command;
      auto [roi, rp] = features_now(&robot, command, controller.gait().Period());
      context.ahead = ComputeTerrainFeatures(roi, rp.first, rp.second);
      decision = chooser.Choose(context);
      current_config = config_index(decision.name);
      controller.gait().SetParams(decision.params);
      meter.Begin(robot, t);
      sample_state();
      next_state = t + controller.gait().Period() / kStateSamplesPerCycle;
    }
    if (follower.done()) break;
    if (options_.progress && t >= next_progress) {
      options_.progress({t, follower.progress(), follower.path_length(),
                         static_cast<int>(out.cycles.size()), false});
      next_progress = t + 1;
    }
  }
  if (sink != nullptr) BBLIB_RETURN_IF_ERROR(sink->Flush());
  // Summary and the paper's operator scores (section V).
  RunSummary& s = out.summary;
  s.distance_m = follower.progress();
  s.time_s = t;
  s.completed = failure.empty() && follower.done();
  s.failure = failure;
  if (out.has_failure_point)
    s.failure_x = out.failure_point.x(), s.failure_y = out.failure_point.y();
  s.energy_wh = run_energy_j / 3600;
  s.cycles = static_cast<int>(out.cycles.size());
  const double mean_distance = distance_samples > 0 ? distance_sum / distance_samples : 0;
  s.position_accuracy = Score(mean_distance, 0.5, 0.1);
  const double epd = travel > 1e-3 ? energy / 3600 / travel : 10;
  s.energy_efficiency = Score(epd, 1.4, 0.14);
  s.stability = s.cycles > 0 ? Score(dsa_sum / s.cycles, 0, 45) : 0;
  return out;
}

}  // namespace bblib::sim
