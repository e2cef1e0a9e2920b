#include "evolution/episode.h"

#include <algorithm>
#include <optional>
#include <string>

#include "graph/evaluator.h"

namespace bblib::evolution {

std::array<double, kMotors> ExpandMotors(const std::vector<double>& neurons) {
  std::array<double, kMotors> m{};
  for (int pair = 0; pair < 3; ++pair) {
    for (int dof = 0; dof < 2; ++dof) {
      const double v = neurons[static_cast<std::size_t>(pair * 2 + dof)];
      m[(pair * 2) * 2 + dof] = v;      // left leg of the pair
      m[(pair * 2 + 1) * 2 + dof] = v;  // right leg (coronal mirrored by the joint axis)
    }
  }
  m[12] = neurons[6];
  m[13] = neurons[7];
  return m;
}

Result<EpisodeResult> RunEpisode(const CtrnnGenome& genome, const TaskSetup& task,
                                 const EpisodeOptions& options) {
  const std::vector<std::string> names = task.SensorNames();
  std::optional<GraphEvaluator> graph;
  std::optional<DirectCtrnn> direct;
  if (options.use_graph) {
    auto created = GraphEvaluator::Create(BuildCtrnnGraph(genome, names, task.step));
    if (!created.ok()) return created.status().Prefixed("CTRNN graph");
    graph.emplace(std::move(created).value());
  } else {
    direct.emplace(genome, task.step);
  }
  SceneOptions scene;
  scene.target_distance = options.distance;
  scene.front_raised = task.front_raised;
  scene.step = task.step;
  SegmentedWorld world(task.robot, scene);
  world.Collide();

  EpisodeResult r;
  NamedValues inputs;
  std::vector<std::string> motor_names;
  for (int i = 0; i < kNeurons; ++i) motor_names.push_back("motor" + std::to_string(i));
  std::vector<double> neurons(kNeurons);
  int still = 0;
  for (int k = 0; k < options.steps; ++k) {
    const std::vector<double> s = SensorValues(task.sensors, world.Sense());
    if (graph) {
      for (std::size_t i = 0; i < names.size(); ++i) inputs[names[i]] = s[i];
      BBLIB_ASSIGN_OR_RETURN(NamedValues out, graph->Step(inputs));
      for (int i = 0; i < kNeurons; ++i) neurons[i] = out[motor_names[i]];
    } else {
      neurons = direct->Step(s);
    }
    world.Step(ExpandMotors(neurons));
    ++r.steps;
    const SensorReading after = world.Sense();
    const double h = world.TargetHeight();
    const bool both_touch = after.touch[0] && after.touch[1];
    const double d0 = after.distance[0], d1 = after.distance[1];
    const bool g = both_touch && d0 > kGraspDistance && d1 > kGraspDistance;
    r.max_height = std::max(r.max_height, h);
    r.max_distance_product = std::max(r.max_distance_product, d0 * d1);
    if (g && !r.grasped) {
      r.grasped = true;
      r.grasp_step = k;
    }
    if (!r.grasped) {
      ++r.steps_before_grasp;
      if (both_touch) ++r.touch_steps;
    }
    if (both_touch && std::min(d0, d1) >= kGraspDistance && h > kLiftHeight) r.success = true;
    if (options.stop_at_grasp && r.grasped) break;
    still = world.MaxRobotSpeed() < kStillSpeed ? still + 1 : 0;
    if (still >= kStillSteps && !r.success) {
      r.stopped_early = true;
      break;
    }
  }
  r.fitness = r.grasped ? 1 + r.max_height : r.max_distance_product;
  return r;
}

}  // namespace bblib::evolution
