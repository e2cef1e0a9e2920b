// A course's ground in ODE: a plane z = 0 and the course's static boxes in their own hash space
// (no bodies), and exact height queries by a downward ray against them. Owns its space, geoms
// and ray. Thread-compatible; HeightAt is not safe to call concurrently on one object.
#pragma once

#include <ode/ode.h>

#include "sim_runner/course.h"
#include "sim_runner/hexapod.h"
#include "sim_runner/ode_handles.h"

namespace bblib::sim {

class Terrain {
 public:
  explicit Terrain(const Course& course);
  Terrain(const Terrain&) = delete;
  Terrain& operator=(const Terrain&) = delete;

  // Height of the ground's top surface at (x, y) (m; 0 on the bare plane).
  double HeightAt(double x, double y) const;

  dSpaceID space() const { return space_.get(); }
  const Course& course() const { return course_; }

 private:
  Course course_;
  SpacePtr space_;
  GeomPtr ray_;
  GeomTag tag_;
};

}  // namespace bblib::sim
