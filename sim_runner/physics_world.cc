#include "sim_runner/physics_world.h"

#include <algorithm>
#include <mutex>
#include <vector>

namespace bblib::sim {
namespace {

// ODE's quickstep reorders constraints with dRandInt, whose seed is one process-wide variable.
// Each world keeps its own seed and steps under this lock with it, so a run is the same
// whatever else runs in the process (at the price of serialising quicksteps across threads).
std::mutex g_ode_random;

}  // namespace

PhysicsWorld::PhysicsWorld(const Course& course, const PhysicsSettings& settings)
    : settings_(settings),
      world_(dWorldCreate()),
      contacts_(dJointGroupCreate(0)),
      terrain_(std::make_unique<Terrain>(course)),
      friction_(course.friction) {
  dWorldSetGravity(world_.get(), 0, 0, -9.81);
  dWorldSetERP(world_.get(), settings_.erp);
  dWorldSetCFM(world_.get(), settings_.cfm);
  dWorldSetQuickStepNumIterations(world_.get(), settings_.iterations);
  dWorldSetContactSurfaceLayer(world_.get(), settings_.surface_layer);
  dWorldSetAutoDisableFlag(world_.get(), 0);
}

PhysicsWorld::~PhysicsWorld() {
  robot_.reset();  // the robot's geoms go before the world's bodies
}

Hexapod& PhysicsWorld::SpawnRobot(const LegGeometry& geometry, const ServoSettings& servo,
                                  const Eigen::Vector3d& position, double yaw,
                                  const JointTargets& q) {
  robot_ = std::make_unique<Hexapod>(world_.get(), geometry, servo, position, yaw, q);
  return *robot_;
}

void PhysicsWorld::NearCallback(void* data, dGeomID a, dGeomID b) {
  auto* self = static_cast<PhysicsWorld*>(data);
  dContact contact[8];
  const int max = std::min(self->settings_.max_contacts, 8);
  const int n = dCollide(a, b, max, &contact[0].geom, sizeof(dContact));
  if (n == 0) return;
  // Which geom is the robot's: tags tell (terrain geoms carry kTerrain).
  const auto* ta = static_cast<const GeomTag*>(dGeomGetData(a));
  const auto* tb = static_cast<const GeomTag*>(dGeomGetData(b));
  const GeomTag* robot_tag = ta != nullptr && ta->kind != GeomTag::Kind::kTerrain ? ta : tb;
  if (robot_tag != nullptr) self->robot_->MarkContact(*robot_tag);
  for (int i = 0; i < n; ++i) {
    dSurfaceParameters& s = contact[i].surface;
    s.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    s.mu = self->friction_;
    s.soft_erp = self->settings_.soft_erp;
    s.soft_cfm = self->settings_.soft_cfm;
    dJointID j = dJointCreateContact(self->world_.get(), self->contacts_.get(), &contact[i]);
    dJointAttach(j, dGeomGetBody(contact[i].geom.g1), dGeomGetBody(contact[i].geom.g2));
  }
}

void PhysicsWorld::Step() {
  if (robot_ != nullptr) {
    robot_->ClearContacts();
    dSpaceCollide2(reinterpret_cast<dGeomID>(robot_->space()),
                   reinterpret_cast<dGeomID>(terrain_->space()), this, &NearCallback);
  }
  {
    std::lock_guard<std::mutex> lock(g_ode_random);
    dRandSetSeed(random_seed_);
    dWorldQuickStep(world_.get(), settings_.step);
    random_seed_ = dRandGetSeed();
  }
  dJointGroupEmpty(contacts_.get());
  time_ += settings_.step;
}

}  // namespace bblib::sim
