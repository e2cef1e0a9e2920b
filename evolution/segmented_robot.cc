#include "evolution/segmented_robot.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>

namespace bblib::evolution {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kLegRange = kPi / 4;   // +-45 deg
constexpr double kBodyRange = kPi / 2;  // 0..90 deg
constexpr double kSensorRange = 5;      // m: distance sensors read 0 beyond
constexpr double kStopSlack = 0.1;      // rad

// ODE's quickstep draws from one process-wide random seed; each world keeps its own and steps
// under this lock (as sim_runner/physics_world.cc does), so a run repeats whatever else runs.
std::mutex g_ode_random;

// Geom tags (the geom's data pointer points at one of these).
enum Tag : int { kGround = 0, kTarget = 1, kSegment = 2, kLeg = 3, kFoot0 = 10 };
const int kTags[] = {kGround, kTarget, kSegment, kLeg, kFoot0 + 0, kFoot0 + 1, kFoot0 + 2,
                     kFoot0 + 3, kFoot0 + 4, kFoot0 + 5};
void* TagPointer(int tag) {
  for (const int& t : kTags) {
    if (t == tag) return const_cast<int*>(&t);
  }
  return nullptr;
}
int TagOf(dGeomID g) {
  const void* data = dGeomGetData(g);
  return data == nullptr ? kGround : *static_cast<const int*>(data);
}
bool IsRobot(int tag) { return tag >= kSegment; }

// Moves body b rigidly by the rotation R about point a.
void RotateAbout(dBodyID b, const dReal* a, const dMatrix3 R) {
  const dReal* p = dBodyGetPosition(b);
  dVector3 rel = {p[0] - a[0], p[1] - a[1], p[2] - a[2], 0};
  dVector3 out;
  dMultiply0_331(out, R, rel);
  dBodySetPosition(b, a[0] + out[0], a[1] + out[1], a[2] + out[2]);
  dMatrix3 next;
  dMultiply0_333(next, R, dBodyGetRotation(b));
  dBodySetRotation(b, next);
}

}  // namespace

SegmentedWorld::SegmentedWorld(const RobotDimensions& dims, const SceneOptions& scene)
    : dims_(dims), scene_(scene) {
  world_ = dWorldCreate();
  space_ = dSimpleSpaceCreate(nullptr);
  contacts_ = dJointGroupCreate(0);
  dWorldSetGravity(world_, 0, 0, -9.81);
  dWorldSetERP(world_, 0.2);
  dWorldSetCFM(world_, 1e-5);
  dWorldSetQuickStepNumIterations(world_, 40);
  dWorldSetAutoDisableFlag(world_, 0);
  ground_ = dCreatePlane(space_, 0, 0, 1, 0);
  dGeomSetData(ground_, TagPointer(kGround));

  const double L = dims.segment_length, W = dims.segment_width, H = dims.segment_height;
  // Feet start resting on the ground (1 mm into it, so the first collision pass sees them).
  const double zc = dims.leg_length + dims.foot_radius + H / 2 - 0.001;
  for (int s = 0; s < 3; ++s) {
    dBodyID b = dBodyCreate(world_);
    dMass m;
    dMassSetBoxTotal(&m, dims.segment_mass, L, W, H);
    dBodySetMass(b, &m);
    dBodySetPosition(b, L * (1 - s), 0, zc);
    dGeomID g = dCreateBox(space_, L, W, H);
    dGeomSetBody(g, b);
    dGeomSetData(g, TagPointer(kSegment));
    segments_[s] = b;
  }
  const double hip_z = zc - H / 2;
  for (int l = 0; l < kLegs; ++l) {
    const int s = l / 2;
    const double side = l % 2 == 0 ? 1 : -1;  // left at +y
    const double x = L * (1 - s) + L / 2 - dims.leg_radius;
    const double y = side * (W / 2 + dims.leg_radius + 0.01);
    dBodyID b = dBodyCreate(world_);
    dMass m;
    dMassSetCapsuleTotal(&m, dims.leg_mass, 3, dims.leg_radius, dims.leg_length);
    dBodySetMass(b, &m);
    dBodySetPosition(b, x, y, hip_z - dims.leg_length / 2);
    dGeomID capsule = dCreateCapsule(space_, dims.leg_radius, dims.leg_length - dims.foot_radius);
    dGeomSetBody(capsule, b);
    dGeomSetOffsetPosition(capsule, 0, 0, dims.foot_radius / 2);
    dGeomSetData(capsule, TagPointer(kLeg));
    dGeomID foot = dCreateSphere(space_, dims.foot_radius);
    dGeomSetBody(foot, b);
    dGeomSetOffsetPosition(foot, 0, 0, -dims.leg_length / 2);
    dGeomSetData(foot, TagPointer(kFoot0 + l));
    legs_[l] = b;
    feet_[l] = foot;
    dJointID u = dJointCreateUniversal(world_, nullptr);
    dJointAttach(u, segments_[s], b);
    dJointSetUniversalAnchor(u, x, y, hip_z);
    // Axis 1 coronal (mirrored: + abducts on both sides), axis 2 sagittal; set in this order so
    // that neither ever coincides with the other's default (ODE warns on parallel axes).
    dJointSetUniversalAxis1(u, side, 0, 0);
    dJointSetUniversalAxis2(u, 0, 1, 0);
    dJointSetUniversalParam(u, dParamLoStop, -kLegRange);
    dJointSetUniversalParam(u, dParamHiStop, kLegRange);
    dJointSetUniversalParam(u, dParamLoStop2, -kLegRange);
    dJointSetUniversalParam(u, dParamHiStop2, kLegRange);
    dJointSetUniversalParam(u, dParamFMax, dims.leg_torque);
    dJointSetUniversalParam(u, dParamFMax2, dims.leg_torque);
    hips_[l] = u;
  }
  for (int j = 0; j < 2; ++j) {
    dJointID h = dJointCreateHinge(world_, nullptr);
    dJointAttach(h, segments_[1], segments_[j == 0 ? 0 : 2]);
    dJointSetHingeAnchor(h, j == 0 ? L / 2 : -L / 2, 0, zc);
    // ODE reads a hinge angle as body1's rotation relative to body2: with these axes a positive
    // angle folds the outer segment's free end up.
    dJointSetHingeAxis(h, 0, j == 0 ? 1 : -1, 0);
    // Servo targets span [0, 90 deg]; the hard stops sit kStopSlack beyond, because a servo
    // holding a joint right at an ODE stop chatters (the flat robot bounced on its front feet).
    dJointSetHingeParam(h, dParamLoStop, -kStopSlack);
    dJointSetHingeParam(h, dParamHiStop, kBodyRange + kStopSlack);
    dJointSetHingeParam(h, dParamFMax, dims.body_torque);
    body_joints_[j] = h;
  }
  if (scene.front_raised) {
    const dReal anchor[3] = {L / 2, 0, zc};
    dMatrix3 R;
    dRFromAxisAndAngle(R, 0, -1, 0, kBodyRange);
    for (dBodyID b : {segments_[0], legs_[0], legs_[1]}) RotateAbout(b, anchor, R);
  }
  target_ = dBodyCreate(world_);
  dMass m;
  const double c = dims.target_size;
  dMassSetBoxTotal(&m, dims.target_mass, c, c, c);
  dBodySetMass(target_, &m);
  dBodySetPosition(target_, 1.5 * L + scene.target_distance + c / 2, 0, c / 2);
  target_geom_ = dCreateBox(space_, c, c, c);
  dGeomSetBody(target_geom_, target_);
  dGeomSetData(target_geom_, TagPointer(kTarget));
}

SegmentedWorld::~SegmentedWorld() {
  dJointGroupDestroy(contacts_);
  dSpaceDestroy(space_);  // destroys its geoms
  dWorldDestroy(world_);
}

void SegmentedWorld::NearCallback(void* data, dGeomID a, dGeomID b) {
  auto* self = static_cast<SegmentedWorld*>(data);
  const int ta = TagOf(a), tb = TagOf(b);
  if (IsRobot(ta) && IsRobot(tb)) return;  // no self-collision
  dContact contact[4];
  const int n = dCollide(a, b, 4, &contact[0].geom, sizeof(dContact));
  if (n == 0) return;
  for (int t : {ta, tb}) {
    if (t >= kFoot0) self->touch_[t - kFoot0] = true;
  }
  if ((ta == kTarget && IsRobot(tb)) || (tb == kTarget && IsRobot(ta))) {
    self->body_touches_target_ = true;
  }
  for (int i = 0; i < n; ++i) {
    dSurfaceParameters& s = contact[i].surface;
    s.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    s.mu = self->dims_.friction;
    s.soft_erp = 0.5;
    s.soft_cfm = 1e-3;
    dJointID j = dJointCreateContact(self->world_, self->contacts_, &contact[i]);
    dJointAttach(j, dGeomGetBody(contact[i].geom.g1), dGeomGetBody(contact[i].geom.g2));
  }
}

void SegmentedWorld::Collide() {
  touch_.fill(false);
  body_touches_target_ = false;
  dSpaceCollide(space_, this, &NearCallback);
}

double SegmentedWorld::JointAngle(int motor) const {
  if (motor >= 12) return dJointGetHingeAngle(body_joints_[motor - 12]);
  dJointID u = hips_[motor / 2];
  return motor % 2 == 0 ? dJointGetUniversalAngle2(u) : dJointGetUniversalAngle1(u);
}

void SegmentedWorld::Step(const std::array<double, kMotors>& commands) {
  auto velocity = [this](double target, double angle) {
    return std::clamp(dims_.kp * (target - angle), -dims_.max_speed, dims_.max_speed);
  };
  for (int m = 0; m < kMotors; ++m) {
    const double c = std::clamp(commands[m], 0.0, 1.0);
    const double target = m >= 12 ? c * kBodyRange : (2 * c - 1) * kLegRange;
    const double v = velocity(target, JointAngle(m));
    if (m >= 12) {
      dJointSetHingeParam(body_joints_[m - 12], dParamVel, v);
    } else {
      dJointSetUniversalParam(hips_[m / 2], m % 2 == 0 ? dParamVel2 : dParamVel, v);
    }
  }
  Collide();
  {
    std::lock_guard<std::mutex> lock(g_ode_random);
    dRandSetSeed(random_seed_);
    dWorldQuickStep(world_, scene_.step);
    random_seed_ = dRandGetSeed();
  }
  dJointGroupEmpty(contacts_);
  time_ += scene_.step;
  // The sensors read the state after the step: one more collision pass for the touch flags.
  Collide();
  dJointGroupEmpty(contacts_);
}

double SegmentedWorld::DistanceToTarget(const dReal* point) const {
  dVector3 local;
  dBodyGetPosRelPoint(target_, point[0], point[1], point[2], local);
  const double h = dims_.target_size / 2;
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double outside = std::max(0.0, std::abs(local[i]) - h);
    d2 += outside * outside;
  }
  return std::sqrt(d2);
}

SensorReading SegmentedWorld::Sense() const {
  SensorReading r;
  // D = 1 - sqrt(d / 5 m), 0 beyond 5 m (docs/evolution.md): with the linear 1 - d/5, eq. 3's
  // D > 0.89 would hold 0.55 m from the target, so feet standing near it counted as a grasp; with
  // the square root it holds within 6 cm, and a foot touching the target reads 0.91.
  auto reading = [](double d) { return d >= kSensorRange ? 0.0 : 1 - std::sqrt(d / kSensorRange); };
  for (int l = 0; l < kLegs; ++l) {
    r.touch[l] = touch_[l];
    r.distance[l] = reading(DistanceToTarget(dGeomGetPosition(feet_[l])));
  }
  dVector3 back;
  dBodyGetRelPointPos(segments_[1], 0, 0, dims_.segment_height / 2, back);
  r.back_distance = reading(DistanceToTarget(back));
  for (int m = 0; m < kMotors; ++m) {
    r.angle[m] = JointAngle(m) / (m >= 12 ? kBodyRange : kLegRange);
  }
  r.body_touches_target = body_touches_target_;
  return r;
}

double SegmentedWorld::TargetHeight() const {
  dReal aabb[6];
  dGeomGetAABB(target_geom_, aabb);
  return std::max(0.0, static_cast<double>(aabb[4]));
}

double SegmentedWorld::MaxRobotSpeed() const {
  double best = 0;
  auto speed = [](dBodyID b) {
    const dReal* v = dBodyGetLinearVel(b);
    return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  };
  for (dBodyID b : segments_) best = std::max(best, speed(b));
  for (dBodyID b : legs_) best = std::max(best, speed(b));
  return best;
}

void SegmentedWorld::PlaceFoot(int leg, double x, double y, double z) {
  const dReal* f = dGeomGetPosition(feet_[leg]);
  const dReal* p = dBodyGetPosition(legs_[leg]);
  dBodySetPosition(legs_[leg], p[0] + (x - f[0]), p[1] + (y - f[1]), p[2] + (z - f[2]));
}

void SegmentedWorld::PlaceTarget(double x, double y, double z) {
  dBodySetPosition(target_, x, y, z);
}

}  // namespace bblib::evolution
