// Owning handles for ODE's C objects (STYLE.md: every C handle is owned by a unique_ptr with a
// deleter on the line that creates it), and the process-wide ODE initialisation.
// Thread-safety: OdeThreadScope must be alive in every thread that touches ODE objects.
#pragma once

#include <ode/ode.h>

#include <memory>
#include <type_traits>

namespace bblib::sim {

struct WorldDeleter {
  void operator()(dxWorld* w) const { dWorldDestroy(w); }
};
struct SpaceDeleter {
  void operator()(dxSpace* s) const { dSpaceDestroy(s); }
};
struct JointGroupDeleter {
  void operator()(dxJointGroup* g) const { dJointGroupDestroy(g); }
};
struct GeomDeleter {
  void operator()(dxGeom* g) const { dGeomDestroy(g); }
};

using WorldPtr = std::unique_ptr<dxWorld, WorldDeleter>;
using SpacePtr = std::unique_ptr<dxSpace, SpaceDeleter>;
using JointGroupPtr = std::unique_ptr<dxJointGroup, JointGroupDeleter>;
using GeomPtr = std::unique_ptr<dxGeom, GeomDeleter>;

// Initialises ODE once per process (idempotent, thread-safe) and allocates ODE's per-thread
// collision data for the calling thread while alive. Create one at the top of each thread that
// builds or steps a world.
class OdeThreadScope {
 public:
  OdeThreadScope();
  ~OdeThreadScope();
  OdeThreadScope(const OdeThreadScope&) = delete;
  OdeThreadScope& operator=(const OdeThreadScope&) = delete;
};

}  // namespace bblib::sim
