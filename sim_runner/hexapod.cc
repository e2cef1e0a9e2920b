#include "sim_runner/hexapod.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace bblib::sim {
namespace {

void ToOde(const Eigen::Matrix3d& r, dMatrix3 out) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[i * 4 + j] = r(i, j);
    out[i * 4 + 3] = 0;
  }
}

Eigen::Vector3d FromOde(const dReal* v) { return {v[0], v[1], v[2]}; }

Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }

// Pose of segment k (0 coxa, 1 femur, 2 tibia) of a leg in the body frame: the segment's local
// z axis along its length (ODE capsules lie along z), centre half a length from its joint.
struct SegmentPose {
  Eigen::Vector3d joint, centre;
  Eigen::Matrix3d rotation;
};
std::array<SegmentPose, 3> LegPoses(const LegGeometry& g, int leg, const LegAngles& q) {
  const double lengths[3] = {g.coxa_length, g.femur_length, g.tibia_length};
  const double elevation[3] = {0, q[1], q[1] + q[2]};
  const Eigen::Matrix3d yaw = Rz(g.MountAngle(leg) + q[0]);
  std::array<SegmentPose, 3> poses;
  Eigen::Vector3d joint = g.Hip(leg);
  for (int k = 0; k < 3; ++k) {
    // Direction (cos e, 0, sin e) in the leg plane = R_y(-e) x; local z -> x by R_y(pi/2).
    const Eigen::Matrix3d r = yaw * Ry(-elevation[k]) * Ry(std::numbers::pi / 2);
    const Eigen::Vector3d dir = r.col(2);
    poses[k] = {joint, joint + dir * (lengths[k] / 2), r};
    joint += dir * lengths[k];
  }
  return poses;
}

}  // namespace

dBodyID Hexapod::MakeSegment(double mass, double radius, double length, GeomTag::Kind kind,
                             int leg, bool with_geom) {
  dBodyID b = dBodyCreate(world_);
  dMass m;
  dMassSetCapsuleTotal(&m, mass, 3, radius, length);  // axis 3 = z, as the capsule geom
  dBodySetMass(b, &m);
  if (with_geom) {
    dGeomID g = dCreateCapsule(space_.get(), radius, length);
    dGeomSetBody(g, b);
    const int index = leg * 4 + (kind == GeomTag::Kind::kFemur ? 1 : 2);
    tags_[index] = {kind, leg};
    dGeomSetData(g, &tags_[index]);
  }
  mass_ += mass;
  return b;
}

Hexapod::Hexapod(dWorldID world, const LegGeometry& geometry, const ServoSettings& servo,
                 const Eigen::Vector3d& position, double yaw, const JointTargets& q)
    : geometry_(geometry), servo_(servo), world_(world), space_(dSimpleSpaceCreate(nullptr)) {
  const LegGeometry& g = geometry_;
  const Eigen::Matrix3d base = Rz(yaw);
  dMatrix3 rot;
  // Body box.
  body_ = dBodyCreate(world_);
  dMass m;
  dMassSetBoxTotal(&m, g.body_mass, g.body_length, g.body_width, g.body_thickness);
  dBodySetMass(body_, &m);
  mass_ = g.body_mass;
  dGeomID body_geom = dCreateBox(space_.get(), g.body_length, g.body_width, g.body_thickness);
  dGeomSetBody(body_geom, body_);
  tags_[kLegs * 4] = {GeomTag::Kind::kBody, -1};
  dGeomSetData(body_geom, &tags_[kLegs * 4]);
  dBodySetPosition(body_, position.x(), position.y(), position.z());
  ToOde(base, rot);
  dBodySetRotation(body_, rot);

  const double masses[3] = {g.coxa_mass, g.femur_mass, g.tibia_mass};
  const double radii[3] = {g.coxa_radius, g.femur_radius, g.tibia_radius};
  const double lengths[3] = {g.coxa_length, g.femur_length, g.tibia_length};
  const GeomTag::Kind kinds[3] = {GeomTag::Kind::kCoxa, GeomTag::Kind::kFemur,
                                  GeomTag::Kind::kTibia};
  for (int leg = 0; leg < kLegs; ++leg) {
    // Straight legs first: the hinges read 0 in the pose where they are created.
    const auto straight = LegPoses(g, leg, {0, 0, 0});
    for (int k = 0; k < 3; ++k) {
      const int j = leg * 3 + k;
      dBodyID s = MakeSegment(masses[k], radii[k], lengths[k], kinds[k], leg, k > 0);
      segments_[j] = s;
      const Eigen::Vector3d c = position + base * straight[k].centre;
      dBodySetPosition(s, c.x(), c.y(), c.z());
      ToOde(base * straight[k].rotation, rot);
      dBodySetRotation(s, rot);
    }
    // Foot sphere: an offset geom at the tibia's tip, one contact per foot.
    dGeomID foot = dCreateSphere(space_.get(), g.foot_radius);
    dGeomSetBody(foot, segments_[leg * 3 + 2]);
    dGeomSetOffsetPosition(foot, 0, 0, g.tibia_length / 2);
    tags_[leg * 4 + 3] = {GeomTag::Kind::kFoot, leg};
    dGeomSetData(foot, &tags_[leg * 4 + 3]);
    feet_[leg] = foot;
    // Hinges: coxa about the body's z axis, femur and tibia about u x z (positive lifts).
    const Eigen::Vector3d u(std::cos(g.MountAngle(leg)), std::sin(g.MountAngle(leg)), 0);
    const Eigen::Vector3d axes[3] = {Eigen::Vector3d::UnitZ(), u.cross(Eigen::Vector3d::UnitZ()),
                                     u.cross(Eigen::Vector3d::UnitZ())};
    for (int k = 0; k < 3; ++k) {
      const int j = leg * 3 + k;
      dJointID h = dJointCreateHinge(world_, nullptr);
      dJointAttach(h, segments_[j], k == 0 ? body_ : segments_[j - 1]);  // child, parent
      const Eigen::Vector3d a = position + base * straight[k].joint;
      const Eigen::Vector3d ax = base * axes[k];
      dJointSetHingeAnchor(h, a.x(), a.y(), a.z());
      dJointSetHingeAxis(h, ax.x(), ax.y(), ax.z());
      dJointSetHingeParam(h, dParamFMax, servo_.max_torque);
      dJointSetHingeParam(h, dParamCFM, servo_.cfm);
      dJointSetFeedback(h, &feedback_[j]);
      joints_[j] = h;
    }
    // Then into the requested pose.
    const auto posed = LegPoses(g, leg, q[leg]);
    for (int k = 0; k < 3; ++k) {
      dBodyID s = segments_[leg * 3 + k];
      const Eigen::Vector3d c = position + base * posed[k].centre;
      dBodySetPosition(s, c.x(), c.y(), c.z());
      ToOde(base * posed[k].rotation, rot);
      dBodySetRotation(s, rot);
    }
  }
}

void Hexapod::ApplyTargets(const JointTargets& q, const JointTargets& qdot) {
  for (int j = 0; j < kJoints; ++j) {
    const int leg = j / 3, k = j % 3;
    const double vel = servo_.kp * (q[leg][k] - JointAngle(j)) + qdot[leg][k];
    dJointSetHingeParam(joints_[j], dParamVel,
                        std::clamp(vel, -servo_.max_speed, servo_.max_speed));
  }
}

double Hexapod::JointAngle(int j) const { return dJointGetHingeAngle(joints_[j]); }
double Hexapod::JointRate(int j) const { return dJointGetHingeAngleRate(joints_[j]); }

double Hexapod::JointTorque(int j) const {
  // tau = axis . (t1 - (anchor - com1) x f1): t1 is about body1's (the child's) centre of mass.
  dVector3 axis, anchor;
  dJointGetHingeAxis(joints_[j], axis);
  dJointGetHingeAnchor(joints_[j], anchor);
  const Eigen::Vector3d com = FromOde(dBodyGetPosition(segments_[j]));
  const dJointFeedback& fb = feedback_[j];
  const Eigen::Vector3d t = FromOde(fb.t1) - (FromOde(anchor) - com).cross(FromOde(fb.f1));
  return FromOde(axis).dot(t);
}

Eigen::Vector3d Hexapod::BodyPosition() const { return FromOde(dBodyGetPosition(body_)); }

Eigen::Matrix3d Hexapod::BodyRotation() const {
  const dReal* r = dBodyGetRotation(body_);
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r[i * 4 + j];
  return m;
}

Eigen::Vector3d Hexapod::BodyLinearVelocity() const {
  return FromOde(dBodyGetLinearVel(body_));
}
Eigen::Vector3d Hexapod::BodyAngularVelocity() const {
  return FromOde(dBodyGetAngularVel(body_));
}
Eigen::Vector3d Hexapod::FootPosition(int leg) const {
  return FromOde(dGeomGetPosition(feet_[leg]));
}

Eigen::Vector3d Hexapod::CenterOfMass() const {
  Eigen::Vector3d sum = BodyPosition() * geometry_.body_mass;
  const double masses[3] = {geometry_.coxa_mass, geometry_.femur_mass, geometry_.tibia_mass};
  for (int j = 0; j < kJoints; ++j) sum += FromOde(dBodyGetPosition(segments_[j])) * masses[j % 3];
  return sum / mass_;
}

double Hexapod::Yaw() const {
  const Eigen::Matrix3d r = BodyRotation();
  return std::atan2(r(1, 0), r(0, 0));
}

void Hexapod::ClearContacts() {
  foot_contact_.fill(false);
  body_contact_ = false;
}

void Hexapod::MarkContact(const GeomTag& tag) {
  if (tag.kind == GeomTag::Kind::kFoot) foot_contact_[tag.leg] = true;
  if (tag.kind == GeomTag::Kind::kBody) body_contact_ = true;
}

int Hexapod::FeetInContact() const {
  return static_cast<int>(std::count(foot_contact_.begin(), foot_contact_.end(), true));
}

}  // namespace bblib::sim
