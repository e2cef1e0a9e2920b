#include "sim_runner/ode_handles.h"

#include <mutex>

namespace bblib::sim {

OdeThreadScope::OdeThreadScope() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  dAllocateODEDataForThread(dAllocateMaskAll);
}

// ODE's per-thread data is released by dCleanupODEAllDataForThread.
OdeThreadScope::~OdeThreadScope() { dCleanupODEAllDataForThread(); }

}  // namespace bblib::sim
