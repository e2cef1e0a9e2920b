#include "evolution/evolve_command.h"

#include <CLI/CLI.hpp>

namespace bblib::evolution {

EvolveCommand::EvolveCommand(CLI::App* app) {
  command_ = app->add_subcommand(
      "evolve", "evolve CTRNN controllers by incremental shaping (Auerbach & Bongard 2009)");
  command_->add_option("--regime", flags_.regime, "1..4 (docs/evolution.md)")->required();
  command_->add_option("--sensors", flags_.sensors, "sensor experiment a..i (regime 2 conditions)");
  command_->add_option("--runs", flags_.runs, "independent runs (seeds seed, seed+1, ...)");
  command_->add_option("--budget", flags_.budget_minutes, "CPU minutes per run");
  command_->add_option("--threads", flags_.threads, "runs at once");
  command_->add_option("--seed", flags_.seed, "first seed");
  command_->add_option("--max-generations", flags_.max_generations, "stop a run after this many");
  command_->add_option("--server", flags_.server, "bblib server URL: store each controller");
  command_->add_option("--token", flags_.token, "bearer token for --server");
  command_->add_option("--out", flags_.out, "append the JSON lines here (default stdout)");
  command_->add_flag("--quiet", flags_.quiet, "no progress lines on stderr");
}

bool EvolveCommand::parsed() const { return command_->parsed(); }

}  // namespace bblib::evolution
