// bblib-sim: the ODE hexapod runner (SPEC section 8). The command line only; the modes are in
// run_modes.cc. CLI11 is included here alone (it is slow to compile).
#include <CLI/CLI.hpp>

#include "evolution/evolve_command.h"
#include "sim_runner/run_modes.h"

namespace {

void AddCommon(CLI::App* app, bblib::sim::CommonFlags* f) {
  app->add_option("--course", f->course, "course name (data/courses) or file")->required();
  app->add_option("--seed", f->seed, "seed (same seed, same run)");
  app->add_option("--max-time", f->max_time, "simulated seconds at most");
  app->add_flag("--json", f->json, "one JSON object per step cycle, then the summary");
  app->add_option("--svg", f->svg, "write the plan view of the run (SVG)");
  app->add_option("--plot", f->plot, "write the per-cycle feature plot (SVG)");
  app->add_flag("--quiet", f->quiet, "no progress line and no cycle lines");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "bblib-sim: a simulated hexapod that walks obstacle courses and reports "
      "experiences"};
  app.require_subcommand(1);

  bblib::sim::RunFlags run;
  CLI::App* run_cmd = app.add_subcommand("run", "walk one configuration over a course");
  AddCommon(run_cmd, &run.common);
  run_cmd->add_option("--config", run.config, "configuration name or file")->required();
  run_cmd->add_option("--out", run.out, "also write each cycle's experience body here");

  bblib::sim::OperatorFlags op;
  CLI::App* op_cmd = app.add_subcommand("operator", "scripted operators build libraries");
  AddCommon(op_cmd, &op.common);
  op_cmd->add_option("--operator", op.operators, "op1..op5 (several allowed)")
      ->delimiter(',')
      ->required();
  op_cmd->add_option("--runs", op.runs, "runs per operator (seeds seed, seed+1, ...)");
  op_cmd->add_option("--threads", op.common.threads, "simulations at once");
  op_cmd->add_option("--out", op.out, "experience file ('-' = stdout)");
  op_cmd->add_option("--server", op.server,
                     "bblib server URL: post each experience (retried with the same id)");
  op_cmd->add_option("--token", op.token, "bearer token for --server");
  op_cmd->add_option("--source", op.source, "source tag (default <course>_<operator>)");

  bblib::sim::AutoFlags autonomous;
  CLI::App* auto_cmd =
      app.add_subcommand("auto", "autonomous traversal: the server chooses each cycle");
  AddCommon(auto_cmd, &autonomous.common);
  auto_cmd->add_option("--server", autonomous.server, "server URL")->required();
  auto_cmd->add_option("--token", autonomous.token, "bearer token");
  auto_cmd->add_option("--casebase", autonomous.casebase, "case base (default hexapod)");
  auto_cmd->add_option("--setups", autonomous.setups, "setups the query admits (default sim,real)")
      ->delimiter(',');
  auto_cmd->add_option("--weights", autonomous.weights,
                       "YAML/JSON file of query weights over the paper's ({state: .., task: ..})");
  auto_cmd->add_option("--fallback", autonomous.fallback, "configuration until it answers");
  auto_cmd->add_option("--out", autonomous.out, "also write each cycle's experience body here");
  auto_cmd->add_option("--source", autonomous.source, "source tag (default auto_<course>)");
  auto_cmd->add_option("--task-speed", autonomous.task_speed,
                       "velocity x target: command (capped at the pattern's SpeedX) or path");
  auto_cmd->add_flag("--no-record", autonomous.no_record,
                     "do not post the experiences to the server");

  bblib::sim::OptimizeFlags opt;
  CLI::App* opt_cmd = app.add_subcommand(
      "optimize", "CMA-ES over the walking pattern in simulation; the best is stored");
  opt_cmd->add_option("--course", opt.course, "course (default flat)");
  opt_cmd->add_option("--speed", opt.speed, "SpeedX of every candidate, mm/s (default 50)");
  opt_cmd->add_option("--objective", opt.objective, "what to minimize: epd (default)");
  opt_cmd->add_option("--start", opt.start, "pattern to start from (default handcrafted)");
  opt_cmd->add_option("--generations", opt.generations, "CMA-ES generations at most");
  opt_cmd->add_option("--lambda", opt.lambda, "population size (default 4 + 3 ln n)");
  opt_cmd->add_option("--sigma", opt.sigma, "initial step size, share of the ranges");
  opt_cmd->add_option("--eval-seconds", opt.eval_seconds, "simulated seconds per candidate");
  opt_cmd->add_option("--seed", opt.seed, "seed (same seed, same result)");
  opt_cmd->add_option("--threads", opt.threads, "candidates simulated at once");
  opt_cmd->add_option("--server", opt.server, "store the best with its evaluation here");
  opt_cmd->add_option("--token", opt.token, "bearer token for --server");
  opt_cmd->add_option("--name", opt.name, "name of the stored behavior");
  opt_cmd->add_option("--out", opt.out, "also write the best's experiences here");
  opt_cmd->add_flag("--json", opt.json, "one JSON object");
  opt_cmd->add_flag("--quiet", opt.quiet, "no progress lines");

  bblib::sim::BenchFlags bench;
  CLI::App* bench_cmd = app.add_subcommand("bench", "real-time factor: runner vs bare world");
  bench_cmd->add_option("--course", bench.course, "course (default outdoor)");
  bench_cmd->add_option("--config", bench.config, "configuration (default handcrafted)");
  bench_cmd->add_option("--seconds", bench.seconds, "simulated seconds per round");
  bench_cmd->add_option("--rounds", bench.rounds, "rounds; the fastest of each counts");
  bench_cmd->add_flag("--json", bench.json, "one JSON object");

  CLI::App* list_cmd = app.add_subcommand("list", "shipped courses, configurations, operators");
  bblib::evolution::EvolveCommand evolve(&app);  // evolution/ (docs/evolution.md)

  CLI11_PARSE(app, argc, argv);
  if (run_cmd->parsed()) return bblib::sim::RunMode(run);
  if (op_cmd->parsed()) return bblib::sim::OperatorMode(op);
  if (bench_cmd->parsed()) return bblib::sim::BenchMode(bench);
  if (auto_cmd->parsed()) return bblib::sim::AutoMode(autonomous);
  if (opt_cmd->parsed()) return bblib::sim::OptimizeMode(opt);
  if (evolve.parsed()) return evolve.Run();
  if (list_cmd->parsed()) return bblib::sim::ListMode();
  return 2;
}
