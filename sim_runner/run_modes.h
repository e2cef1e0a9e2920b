// The modes of `bblib-sim` behind the command line (SPEC section 8): `run` (one configuration,
// no server), `operator` (scripted operators writing experiences to a sink) and `bench`.
// Each returns the process exit code after printing its output; errors go to stderr as a
// Status. Runs several independent simulations on `threads` threads; output stays in job order
// and so is the same for any thread count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace bblib::sim {

struct CommonFlags {
  std::string course = "flat";
  std::uint64_t seed = 1;
  double max_time = 600;
  bool json = false;
  std::string svg;   // plan view file
  std::string plot;  // per-cycle feature plot file
  int threads = 1;
  bool quiet = false;  // no progress line
};

struct RunFlags {
  CommonFlags common;
  std::string config = "handcrafted";
  std::string out;  // also write the experiences' POST bodies here
};

struct OperatorFlags {
  CommonFlags common;
  std::vector<std::string> operators = {"op1"};
  int runs = 1;  // seeds seed .. seed + runs - 1 per operator
  std::string out = "-";
  std::string server;  // bblib server URL: experiences go to it (HTTP sink)
  std::string token;
  std::string source;  // default <course>_<operator>
};

struct AutoFlags {
  CommonFlags common;
  std::string server;  // required
  std::string token;
  std::string casebase = "hexapod";
  std::vector<std::string> setups = {"sim", "real"};
  std::string weights;                   // file overriding the paper's query weights
  std::string fallback = "handcrafted";  // until the server first answers
  std::string out;                       // also write the experiences here
  std::string source;                    // default auto_<course>
  bool no_record = false;                // do not post the experiences to the server
  std::string task_speed = "command";  // velocity x target: "command" or "path"
};

struct OptimizeFlags {
  std::string course = "flat";
  double speed = 50;  // mm/s, SpeedX of every candidate
  std::string objective = "epd";
  std::string start = "handcrafted";  // the pattern the search starts from
  int generations = 12;
  int lambda = 0;       // 0: CMA-ES's default
  double sigma = 0.15;  // in units of the parameters' ranges
  double eval_seconds = 30;
  std::uint64_t seed = 1;
  int threads = 1;
  std::string server;  // store the best with its evaluation here
  std::string token;
  std::string name;  // default optimized_<course>_<objective><speed>-<hash>
  std::string out;   // also write the best's experiences here
  bool json = false;
  bool quiet = false;
};

struct BenchFlags {
  std::string course = "outdoor";
  std::string config = "handcrafted";
  double seconds = 60;
  int rounds = 2;
  bool json = false;
};

int RunMode(const RunFlags& flags);
int OperatorMode(const OperatorFlags& flags);
int BenchMode(const BenchFlags& flags);
// Autonomous traversal: the follower's commands and the server's configurations; each cycle's
// experience is posted back to the server (unless no_record), with ids
// <source>-e<library experiences at the start>-s<seed>-<cycle>, so a rerun on a grown library
// records new experiences while a retry within a run stays a duplicate.
int AutoMode(const AutoFlags& flags);
// Optimization of a walking pattern by CMA-ES in simulation; the best is stored as a new
// parameter behavior with its evaluation (the experiences of its evaluation run, setup sim).
int OptimizeMode(const OptimizeFlags& flags);
// Lists the shipped courses and configurations.
int ListMode();

}  // namespace bblib::sim
