#include "sim_runner/terrain.h"

#include <Eigen/Geometry>
#include <algorithm>

namespace bblib::sim {
namespace {

constexpr double kRayTop = 20.0;  // rays start this high and reach the plane

struct RayHits {
  double top = 0;
};

void RayCallback(void* data, dGeomID a, dGeomID b) {
  dContactGeom contact[4];
  const int n = dCollide(a, b, 4, contact, sizeof(dContactGeom));
  auto* hits = static_cast<RayHits*>(data);
  for (int i = 0; i < n; ++i) hits->top = std::max(hits->top, contact[i].pos[2]);
}

}  // namespace

Terrain::Terrain(const Course& course)
    : course_(course), space_(dHashSpaceCreate(nullptr)), ray_(dCreateRay(nullptr, 2 * kRayTop)) {
  tag_.kind = GeomTag::Kind::kTerrain;
  dHashSpaceSetLevels(space_.get(), -3, 3);
  dGeomID plane = dCreatePlane(space_.get(), 0, 0, 1, 0);
  dGeomSetData(plane, &tag_);
  for (const TerrainBox& b : course_.boxes) {
    dGeomID g = dCreateBox(space_.get(), b.size.x(), b.size.y(), b.size.z());
    dGeomSetPosition(g, b.centre.x(), b.centre.y(), b.centre.z());
    const Eigen::Matrix3d r =
        (Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(b.pitch, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(b.roll, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    dMatrix3 m;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) m[i * 4 + j] = r(i, j);
      m[i * 4 + 3] = 0;
    }
    dGeomSetRotation(g, m);
    dGeomSetData(g, &tag_);
  }
}

double Terrain::HeightAt(double x, double y) const {
  dGeomRaySet(ray_.get(), x, y, kRayTop, 0, 0, -1);
  RayHits hits;
  dSpaceCollide2(ray_.get(), reinterpret_cast<dGeomID>(space_.get()), &hits, &RayCallback);
  return hits.top;
}

}  // namespace bblib::sim
