// `bblib-sim evolve --regime 1|2|3|4 [--sensors a..i] --runs N --budget MINUTES --threads T
// [--server URL]`: N independent incremental-shaping runs (seeds seed .. seed+N-1) on T
// threads, each with a CPU budget; one JSON line per run on stdout (or --out), and with
// --server each evolved controller stored in the library (evolution/library_writer.h).
// Returns the process exit code: 0 all runs done (and stored), 1 an error, 2 bad flags.
#pragma once

#include <cstdint>
#include <string>

namespace bblib::evolution {

struct EvolveFlags {
  int regime = 2;
  std::string sensors;        // "" or one letter a..i
  int runs = 1;
  double budget_minutes = 1;  // CPU minutes per run
  int threads = 1;
  std::uint64_t seed = 1;
  long max_generations = -1;  // optional cap (tests, smoke runs)
  std::string server;
  std::string token;
  std::string out;            // JSON lines file; empty: stdout
  bool quiet = false;
};

int EvolveMode(const EvolveFlags& flags);

// One run's JSON line (the fields of docs/evolution.md).
struct ShapingResult;
struct TaskSetup;
std::string RunJson(const TaskSetup& task, std::uint64_t seed, const ShapingResult& run,
                    const std::string& stored_as);

}  // namespace bblib::evolution
