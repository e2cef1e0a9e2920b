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
  std::string svg;    // plan view file
  std::string plot;   // per-cycle feature plot file
  int threads = 1;
  bool quiet = false; // no progress line
};

struct RunFlags {
  CommonFlags common;
  std::string config = "handcrafted";
  std::string out;    // also write the experiences' POST bodies here
};

struct OperatorFlags {
  CommonFlags common;
  std::vector<std::string> operators = {"op1"};
  int runs = 1;       // seeds seed .. seed + runs - 1 per operator
  std::string out = "-";
  std::string server;  // bblib server URL: experiences go to it (HTTP sink)
  std::string token;
  std::string source; // default <course>_<operator>
};

struct AutoFlags {
  CommonFlags common;
  std::string server;                 // required
  std::string token;
  std::string fallback = "handcrafted";  // until the server first answers
  std::string out;                    // also write the experiences here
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
// Autonomous traversal: the follower's commands and the server's configurations.
int AutoMode(const AutoFlags& flags);
// Lists the shipped courses and configurations.
int ListMode();

}  // namespace bblib::sim
