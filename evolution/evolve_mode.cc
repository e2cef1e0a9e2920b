#include "evolution/evolve_mode.h"

#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "core/canonical.h"
#include "evolution/ode_scope.h"
#include "evolution/shaping.h"
#include "evolution/task.h"
#ifdef BBLIB_EVOLUTION_HAS_HTTP
#include "evolution/library_writer.h"
#endif

namespace bblib::evolution {

std::string RunJson(const TaskSetup& task, std::uint64_t seed, const ShapingResult& run,
                    const std::string& stored_as) {
  std::ostringstream o;
  o << "{\"task\":" << JsonQuote(task.Label()) << ",\"regime\":" << task.regime
    << ",\"sensors\":" << task.sensors.size() << ",\"seed\":" << seed
    << ",\"adaptation_rate\":" << FormatNumber(run.final_distance)
    << ",\"start_distance\":" << FormatNumber(run.start_distance)
    << ",\"last_success_distance\":" << FormatNumber(run.last_success_distance)
    << ",\"specialization\":" << FormatNumber(run.specialization)
    << ",\"specialization_measured\":" << (run.specialization_measured ? "true" : "false")
    << ",\"generations\":" << run.generations << ",\"evaluations\":" << run.evaluations
    << ",\"eval_steps\":" << run.eval_steps << ",\"hardenings\":" << run.hardenings
    << ",\"easings\":" << run.easings << ",\"cpu_seconds\":" << FormatNumber(run.cpu_seconds);
  if (!stored_as.empty()) o << ",\"stored_as\":" << JsonQuote(stored_as);
  o << "}";
  return o.str();
}

int EvolveMode(const EvolveFlags& f) {
  char experiment = 0;
  if (f.sensors.size() > 1) {
    std::fprintf(stderr, "error: --sensors is one letter a..i\n");
    return 2;
  }
  if (!f.sensors.empty()) experiment = f.sensors[0];
  auto task = MakeTask(f.regime, experiment);
  if (!task.ok()) {
    std::fprintf(stderr, "error: %s\n", task.status().ToString().c_str());
    return 2;
  }
  if (f.runs < 1 || f.threads < 1 || !(f.budget_minutes > 0)) {
    std::fprintf(stderr, "error: --runs and --threads are >= 1, --budget > 0 minutes\n");
    return 2;
  }
#ifdef BBLIB_EVOLUTION_HAS_HTTP
  std::unique_ptr<client::Client> client;
  if (!f.server.empty()) {
    client::ClientOptions options;
    options.url = f.server;
    options.token = f.token;
    auto created = client::Client::Create(options);
    Status ready = created.ok() ? EnsureEvolutionCaseBase(created->get()) : created.status();
    if (!ready.ok()) {
      std::fprintf(stderr, "error: %s\n", ready.ToString().c_str());
      return 1;
    }
    client = std::move(created).value();
  }
#else
  if (!f.server.empty()) {
    std::fprintf(stderr, "error: --server needs the C++ client (not built)\n");
    return 2;
  }
#endif
  std::ofstream file;
  if (!f.out.empty()) {
    file.open(f.out, std::ios::app);
    if (!file.good()) {
      std::fprintf(stderr, "error: cannot write %s\n", f.out.c_str());
      return 1;
    }
  }
  std::ostream& out = f.out.empty() ? std::cout : file;
  std::mutex mu;  // output and the client
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  auto worker = [&]() {
    OdeScope ode;
    for (int i = next++; i < f.runs; i = next++) {
      const std::uint64_t seed = f.seed + static_cast<std::uint64_t>(i);
      ShapingOptions options;
      options.seed = seed;
      options.cpu_budget_seconds = f.budget_minutes * 60;
      options.max_generations = f.max_generations;
      auto run = RunShaping(*task, options);
      std::lock_guard<std::mutex> lock(mu);
      if (!run.ok()) {
        std::fprintf(stderr, "error: run %llu: %s\n", static_cast<unsigned long long>(seed),
                     run.status().ToString().c_str());
        failed = true;
        continue;
      }
      std::string stored;
#ifdef BBLIB_EVOLUTION_HAS_HTTP
      if (client) {
        auto s = StoreRun(client.get(), *task, seed, *run);
        if (!s.ok()) {
          std::fprintf(stderr, "error: run %llu: %s\n", static_cast<unsigned long long>(seed),
                       s.status().ToString().c_str());
          failed = true;
        } else {
          stored = s->configuration;
        }
      }
#endif
      out << RunJson(*task, seed, *run, stored) << "\n" << std::flush;
      if (!f.quiet) {
        std::fprintf(stderr, "run %llu: target %.2f m, specialization %.3f, %ld generations\n",
                     static_cast<unsigned long long>(seed), run->final_distance,
                     run->specialization, run->generations);
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::min(f.threads, f.runs); ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  return failed ? 1 : 0;
}

}  // namespace bblib::evolution
