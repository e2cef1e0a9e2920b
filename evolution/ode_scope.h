// ODE's process-wide initialisation and per-thread data for evolution runs (the same calls as
// sim_runner/ode_handles.h's OdeThreadScope; evolution/ does not depend on sim_runner/).
// Create one at the top of every thread that builds or steps a SegmentedWorld. Thread-safe.
#pragma once

namespace bblib::evolution {

class OdeScope {
 public:
  OdeScope();
  ~OdeScope();
  OdeScope(const OdeScope&) = delete;
  OdeScope& operator=(const OdeScope&) = delete;
};

}  // namespace bblib::evolution
