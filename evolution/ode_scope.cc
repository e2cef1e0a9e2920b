#include "evolution/ode_scope.h"

#include <ode/ode.h>

#include <mutex>

namespace bblib::evolution {

OdeScope::OdeScope() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  dAllocateODEDataForThread(dAllocateMaskAll);
}

OdeScope::~OdeScope() { dCleanupODEAllDataForThread(); }

}  // namespace bblib::evolution
