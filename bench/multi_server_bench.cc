// Several bblib servers on one PostgreSQL library (issue 9), in one run:
//   (a) durable experience ingest over HTTP: one server on an SQLite file (synchronous FULL,
//       the baseline), then one, two and three servers on one PostgreSQL library, the same
//       total number of client connections spread over the servers;
//   (b) query throughput on the same libraries (after a query library of --configs x
//       --contexts evaluations was recorded through the first server);
//   (c) catch-up: how long after a write through server 0 is acknowledged the queries of the
//       other servers see it (idle, and while the others ingest), and how long the others take
//       to see the query library.
// Servers run in-process (Service + HttpServer, each with its own connections, writer and
// follower, as separate `bblib serve` processes would) on 127.0.0.1 with OS-chosen ports; each
// PostgreSQL scenario uses a fresh schema, dropped afterwards. The PostgreSQL server comes from
// --pg, BBLIB_TEST_PG_URL, or libpq's environment (PGHOST, as `pg_virtualenv` sets it).
//
//   pg_virtualenv build-h1/bin/multi_server_bench [--seconds 3] [--connections 12]
//       [--configs 5] [--contexts 400] [--probes 20] [--pg URL] [--dir DIR] [--fsync-on]
// --fsync-on turns fsync on in the PostgreSQL server (ALTER SYSTEM; meant for a throwaway
// pg_virtualenv cluster, which runs with fsync off).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <pqxx/pqxx>
#include <string>
#include <thread>
#include <vector>

#include "bench/http_bench_library.h"
#include "bench/http_load.h"
#include "protocol/query_json.h"

namespace bblib::bench {
namespace {

using Clock = std::chrono::steady_clock;

struct Args {
  double seconds = 3;
  int connections = 12;
  int configs = 5;
  int contexts = 400;
  int probes = 20;
  std::string pg;
  std::string dir;
  bool fsync_on = false;
};

Args ParseArgs(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    std::string flag = argv[i];
    if (flag == "--fsync-on") {
      args.fsync_on = true;
      continue;
    }
    if (i + 1 >= argc) flag = "--help";
    std::string value = i + 1 < argc ? argv[++i] : "";
    if (flag == "--seconds")
      args.seconds = std::atof(value.c_str());
    else if (flag == "--connections")
      args.connections = std::max(1, std::atoi(value.c_str()));
    else if (flag == "--configs")
      args.configs = std::max(1, std::atoi(value.c_str()));
    else if (flag == "--contexts")
      args.contexts = std::max(1, std::atoi(value.c_str()));
    else if (flag == "--probes")
      args.probes = std::max(1, std::atoi(value.c_str()));
    else if (flag == "--pg")
      args.pg = value;
    else if (flag == "--dir")
      args.dir = value;
    else {
      std::fprintf(stderr,
                   "usage: multi_server_bench [--seconds S] [--connections C] "
                   "[--configs K] [--contexts N] [--probes P] [--pg URL] [--dir DIR] "
                   "[--fsync-on]\n");
      std::exit(2);
    }
  }
  if (args.pg.empty()) {
    const char* url = std::getenv("BBLIB_TEST_PG_URL");
    if (url != nullptr && *url != '\0')
      args.pg = url;
    else if (std::getenv("PGHOST") != nullptr || std::getenv("PGDATABASE") != nullptr) {
      args.pg = "postgresql://";
    }
  }
  return args;
}

// A fresh schema on the PostgreSQL server for one scenario; dropped when destroyed.
class PgSchema {
 public:
  PgSchema(const std::string& server, const std::string& name)
      : server_(server), name_(name + "_" + std::to_string(::getpid())) {
    pqxx::connection connection(server_);
    pqxx::nontransaction work(connection);
    work.exec("DROP SCHEMA IF EXISTS " + name_ + " CASCADE; CREATE SCHEMA " + name_);
  }
  ~PgSchema() {
    try {
      pqxx::connection connection(server_);
      pqxx::nontransaction work(connection);
      work.exec("DROP SCHEMA IF EXISTS " + name_ + " CASCADE");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "multi_server_bench: cannot drop %s: %s\n", name_.c_str(), e.what());
    }
  }
  std::string url() const {
    return server_ + (server_.find('?') == std::string::npos ? "?" : "&") +
           "options=-csearch_path%3D" + name_;
  }

 private:
  std::string server_;
  std::string name_;
};

// The same load on every server at once, `connections` spread over them; requests/s summed.
LoadResult LoadAll(
    const std::vector<std::unique_ptr<BenchServer>>& servers, int connections, double seconds,
    const std::string& path,
    const std::function<std::string(int server, int connection, std::uint64_t seq)>& body) {
  std::vector<LoadResult> results(servers.size());
  std::vector<std::thread> threads;
  int n = static_cast<int>(servers.size());
  for (int s = 0; s < n; ++s) {
    threads.emplace_back([&, s] {
      LoadSpec spec;
      spec.port = servers[static_cast<std::size_t>(s)]->port();
      spec.path = path;
      spec.connections = connections / n + (s < connections % n ? 1 : 0);
      spec.duration = std::chrono::milliseconds(static_cast<int>(seconds * 1000));
      spec.body = [&, s](int c, std::uint64_t seq) { return body(s, c, seq); };
      results[static_cast<std::size_t>(s)] = RunLoad(spec);
    });
  }
  for (auto& t : threads) t.join();
  LoadResult total;
  for (const auto& r : results) {
    total.requests += r.requests;
    total.errors += r.errors;
    if (total.first_error.empty()) total.first_error = r.first_error;
    total.requests_per_second += r.requests_per_second;
    total.p50_ms = std::max(total.p50_ms, r.p50_ms);  // the worst server's
    total.p99_ms = std::max(total.p99_ms, r.p99_ms);
  }
  return total;
}

// The probe context (step_hazard 0.3: no ingest or query-library experience is there).
std::string ProbeExperience(const std::string& id) {
  return R"({"experience_id": ")" + id +
         R"(", "configuration": "walk", "setup": "sim", "source": "probe", "outcome": "ok",)"
         R"( "state": {"step_hazard": 0.3, "slope_x": 0, "slope_y": 0, "roughness": 0},)"
         R"( "performance": {"velocity_x": {"mean": 50, "std": 3.1}, "velocity_y": 1,)"
         R"( "turn_rate": 0, "body_height": 250, "body_width": 890, "ssm": 140, "dsa": 20,)"
         R"( "epd": 0.73, "power": 119, "body_vibration": 4}})";
}

const char* kProbeQuery =
    R"({"state": {"step_hazard": 0.3, "slope_x": 0, "slope_y": 0, "roughness": 0},)"
    R"( "setups": ["sim"], "prefer_real": false, "criticize": false, "k": 100})";

// n of configuration walk's evaluation in the probe context, as the server's queries see it.
std::int64_t ProbeN(httplib::Client& client) {
  static const Schema schema = ReferenceHexapodSchema();
  auto r = client.Post("/v1/casebases/hexapod/query", kProbeQuery, "application/json");
  if (!r || r->status != 200) return -1;
  auto answer = DecodeAnswer(r->body, schema);
  if (!answer.ok()) return -1;
  std::size_t hazard = 0;
  while (hazard < schema.state.size() && schema.state[hazard].name != "step_hazard") ++hazard;
  for (const auto& c : answer->candidates) {
    const std::vector<int>& bins = c.evaluation.context;  // one bin per state feature
    if (c.configuration == "walk" && hazard < bins.size() &&
        bins[hazard] == schema.state[hazard].Bin(0.3)) {
      return c.evaluation.n;
    }
  }
  return 0;
}

struct Probes {
  std::vector<double> ms;  // from the acknowledgement through server 0 to visible on another
  int lost = 0;            // not visible within 10 s
};

// `count` probe experiences posted to server 0; after each, every other server is polled
// (every 2 ms) until its queries count it.
void Probe(const std::vector<std::unique_ptr<BenchServer>>& servers, int count,
           const std::string& tag, std::int64_t* posted, Probes* out) {
  httplib::Client writer("127.0.0.1", servers[0]->port());
  for (int i = 0; i < count; ++i) {
    auto r = writer.Post("/v1/casebases/hexapod/experiences",
                         ProbeExperience(tag + std::to_string(i)), "application/json");
    if (!r || r->status != 201) {
      ++out->lost;
      continue;
    }
    ++*posted;
    Clock::time_point acked = Clock::now();
    for (std::size_t s = 1; s < servers.size(); ++s) {
      httplib::Client reader("127.0.0.1", servers[s]->port());
      while (ProbeN(reader) < *posted && Clock::now() - acked < std::chrono::seconds(10)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      if (ProbeN(reader) < *posted) {
        ++out->lost;
        continue;
      }
      out->ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - acked).count());
    }
  }
}

struct Scenario {
  std::string name;
  LoadResult ingest, query;
  Probes idle, loaded;
  double library_catch_up_ms = 0;  // the others answer the query library as server 0 does
};

void PrintLoad(const char* what, const LoadResult& r) { PrintLoadRow(what, r, 7); }

void PrintProbes(const char* what, Probes probes) {
  if (probes.ms.empty() && probes.lost == 0) return;
  double p50 = Quantile(probes.ms, 0.5), p99 = Quantile(probes.ms, 0.99);
  double max = probes.ms.empty() ? 0 : *std::max_element(probes.ms.begin(), probes.ms.end());
  std::printf(
      "    catch-up %-7s median %6.0f ms  p99 %6.0f ms  max %6.0f ms  (%zu probes, %d "
      "not seen in 10 s)\n",
      what, p50, p99, max, probes.ms.size(), probes.lost);
}

Scenario Run(const std::string& name, const std::vector<std::string>& dbs, const Args& args) {
  Scenario out;
  out.name = name;
  std::vector<std::unique_ptr<BenchServer>> servers;
  for (const auto& db : dbs) {
    servers.push_back(std::make_unique<BenchServer>(db, SyncMode::kFull, 256, 16));
    if (!servers.back()->ok()) {
      std::fprintf(stderr, "multi_server_bench: %s: a server did not start\n", name.c_str());
      std::exit(1);
    }
  }
  if (!AddWalkConfiguration(*servers[0])) std::exit(1);
  // (a) ingest: unique experiences, a few contexts per connection.
  out.ingest = LoadAll(servers, args.connections, args.seconds, "/v1/casebases/hexapod/experiences",
                       [&](int s, int c, std::uint64_t seq) {
                         return ExperienceBody(name + "-" + std::to_string(s) + "-" +
                                                   std::to_string(c) + "-" + std::to_string(seq),
                                               c, seq);
                       });
  // (c) catch-up after a big write: the query library through server 0.
  if (!BuildQueryLibrary(*servers[0], args.configs, args.contexts)) std::exit(1);
  Clock::time_point built = Clock::now();
  {
    httplib::Client first("127.0.0.1", servers[0]->port());
    auto expected = first.Post("/v1/casebases/hexapod/query", QueryBody(), "application/json");
    for (std::size_t s = 1; s < servers.size() && expected; ++s) {
      httplib::Client other("127.0.0.1", servers[s]->port());
      while (Clock::now() - built < std::chrono::seconds(30)) {
        auto got = other.Post("/v1/casebases/hexapod/query", QueryBody(), "application/json");
        if (got && got->body == expected->body) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    }
    if (servers.size() > 1) {
      out.library_catch_up_ms =
          std::chrono::duration<double, std::milli>(Clock::now() - built).count();
    }
  }
  // (b) queries.
  out.query = LoadAll(servers, args.connections, args.seconds, "/v1/casebases/hexapod/query",
                      [](int, int, std::uint64_t) { return QueryBody(); });
  // (c) catch-up of small writes, idle and while the other servers ingest.
  if (servers.size() > 1) {
    std::int64_t posted = 0;
    Probe(servers, args.probes, "idle-", &posted, &out.idle);
    std::atomic<bool> done{false};
    std::thread load([&] {
      std::vector<std::thread> clients;
      for (std::size_t s = 1; s < servers.size(); ++s) {
        for (int c = 0; c < 2; ++c) {
          clients.emplace_back([&, s, c] {
            httplib::Client client("127.0.0.1", servers[s]->port());
            for (std::uint64_t seq = 0; !done; ++seq) {
              (void)client.Post("/v1/casebases/hexapod/experiences",
                                ExperienceBody("load-" + std::to_string(s) + "-" +
                                                   std::to_string(c) + "-" + std::to_string(seq),
                                               c, seq),
                                "application/json");
            }
          });
        }
      }
      for (auto& t : clients) t.join();
    });
    Probe(servers, args.probes, "loaded-", &posted, &out.loaded);
    done = true;
    load.join();
  }
  for (auto& server : servers) server->Stop();
  return out;
}

int Main(int argc, char** argv) {
  Args args = ParseArgs(argc, argv);
  if (args.pg.empty()) {
    std::fprintf(stderr,
                 "multi_server_bench: no PostgreSQL server: pass --pg URL, set "
                 "BBLIB_TEST_PG_URL, or run it inside pg_virtualenv\n");
    return 2;
  }
  std::string dir = args.dir;
  if (dir.empty()) {
    char pattern[] = "/tmp/bblib-multi-bench-XXXXXX";
    if (mkdtemp(pattern) == nullptr) return 1;
    dir = pattern;
  }
  try {
    pqxx::connection connection(args.pg);
    pqxx::nontransaction work(connection);
    if (args.fsync_on) {
      work.exec("ALTER SYSTEM SET fsync = on");
      work.exec("SELECT pg_reload_conf()");
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    std::printf("PostgreSQL %s: fsync %s, synchronous_commit %s\n",
                work.exec1("SHOW server_version")[0].c_str(), work.exec1("SHOW fsync")[0].c_str(),
                work.exec1("SHOW synchronous_commit")[0].c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "multi_server_bench: %s\n", e.what());
    return 1;
  }
  FsyncTime fsync = MeasureFsync(dir, 20);
  std::printf(
      "fsync in %s: %.3f ms (fdatasync %.3f ms); %d connections, %.1f s per load, "
      "query library %d x %d, %u cores\n",
      dir.c_str(), fsync.fsync_ms, fsync.fdatasync_ms, args.connections, args.seconds, args.configs,
      args.contexts, std::thread::hardware_concurrency());

  std::vector<Scenario> scenarios;
  scenarios.push_back(Run("sqlite1", {dir + "/sqlite.db"}, args));
  for (int n = 1; n <= 3; ++n) {
    PgSchema schema(args.pg, "bblib_bench_pg" + std::to_string(n));
    scenarios.push_back(
        Run("pg" + std::to_string(n), std::vector<std::string>(n, schema.url()), args));
  }
  const Scenario& base = scenarios[0];
  for (const auto& s : scenarios) {
    std::printf("%s (%s)\n", s.name.c_str(),
                s.name == "sqlite1" ? "one server, SQLite file, synchronous FULL"
                                    : "servers on one PostgreSQL library");
    PrintLoad("ingest", s.ingest);
    PrintLoad("query", s.query);
    PrintProbes("idle", s.idle);
    PrintProbes("loaded", s.loaded);
    if (s.library_catch_up_ms > 0) {
      std::printf("    catch-up of the query library: %.0f ms\n", s.library_catch_up_ms);
    }
    if (&s != &base) {
      std::printf("    vs sqlite1: ingest %.2fx, query %.2fx\n",
                  s.ingest.requests_per_second / base.ingest.requests_per_second,
                  s.query.requests_per_second / base.query.requests_per_second);
    }
  }
  const Scenario& pg1 = scenarios[1];
  for (std::size_t i = 2; i < scenarios.size(); ++i) {
    std::printf("%s vs pg1: ingest %.2fx, query %.2fx\n", scenarios[i].name.c_str(),
                scenarios[i].ingest.requests_per_second / pg1.ingest.requests_per_second,
                scenarios[i].query.requests_per_second / pg1.query.requests_per_second);
  }
  if (args.dir.empty()) std::filesystem::remove_all(dir);
  return 0;
}

}  // namespace
}  // namespace bblib::bench

int main(int argc, char** argv) { return bblib::bench::Main(argc, argv); }
