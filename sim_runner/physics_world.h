// The ODE world of one simulation: gravity, solver settings, the terrain and the hexapod, and
// the contact pass (robot geoms against the terrain only; the robot's own segments do not
// collide). Contacts use dContactApprox1 so that mu is a friction coefficient, with soft ERP
// and CFM (docs/simulation.md lists the values and where they come from).
// Owns the world, contact group, terrain and robot (destroyed robot first). Thread-compatible:
// one PhysicsWorld per thread, with an OdeThreadScope alive in that thread.
#pragma once

#include <memory>

#include "sim_runner/hexapod.h"
#include "sim_runner/ode_handles.h"
#include "sim_runner/terrain.h"

namespace bblib::sim {

struct PhysicsSettings {
  double step = 0.002;     // s
  int iterations = 20;     // quickstep iterations
  double erp = 0.2, cfm = 1e-5;
  double soft_erp = 0.2, soft_cfm = 1e-4;
  double surface_layer = 0.001;
  int max_contacts = 4;    // per geom pair
};

class PhysicsWorld {
 public:
  PhysicsWorld(const Course& course, const PhysicsSettings& settings);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  // Places the robot (replacing any earlier one) with its body centre at `position`.
  Hexapod& SpawnRobot(const LegGeometry& geometry, const ServoSettings& servo,
                      const Eigen::Vector3d& position, double yaw, const JointTargets& q);

  // One collision pass and one quickstep of settings().step seconds.
  void Step();

  Hexapod& robot() { return *robot_; }
  const Terrain& terrain() const { return *terrain_; }
  const PhysicsSettings& settings() const { return settings_; }
  double time() const { return time_; }

 private:
  static void NearCallback(void* data, dGeomID a, dGeomID b);

  PhysicsSettings settings_;
  WorldPtr world_;
  JointGroupPtr contacts_;
  std::unique_ptr<Terrain> terrain_;
  std::unique_ptr<Hexapod> robot_;
  double friction_;
  double time_ = 0;
  unsigned long random_seed_ = 0;  // this world's state of ODE's constraint-order generator
};

}  // namespace bblib::sim
