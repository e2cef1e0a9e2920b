// The `evolve` subcommand of bblib-sim, registered on the runner's CLI11 app so sim_runner's
// main.cc needs one line to construct it and one to dispatch (flags: evolution/evolve_mode.h).
// Owns its flags; lives as long as the app. Not thread-safe (the command line).
#pragma once

#include "evolution/evolve_mode.h"

namespace CLI {
class App;
}

namespace bblib::evolution {

class EvolveCommand {
 public:
  explicit EvolveCommand(CLI::App* app);
  bool parsed() const;
  int Run() const { return EvolveMode(flags_); }

 private:
  CLI::App* command_ = nullptr;
  EvolveFlags flags_;
};

}  // namespace bblib::evolution
