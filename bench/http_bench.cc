// bblib's HTTP load benchmark (issue 4): in one run, requests/s and p50/p99 of
//   (a) durable experience ingest (synchronous FULL, a library file on disk, group commit),
//   (b) the same with each request committed on its own (WriteQueueOptions::max_batch = 1),
//   (c) a bare cpp-httplib echo server with the same thread pool, TCP_NODELAY and keep-alive,
//   (d) queries on a 10 000-evaluation library with 1 connection (p50) and N (throughput, p99),
// plus the measured fsync time of the file system, and the ratios against the targets.
// Every server runs in-process on 127.0.0.1 with an OS-chosen port; every load loop is bounded
// by time (--seconds) and count. Figures are medians over --repeats.
//
//   build-bench/bin/http_bench [--seconds 1.5] [--repeats 3] [--connections 32] [--dir DIR]
//                              [--only ingest|group|echo|writer|query] [--client httplib|raw]
//                              [--plain on|off]
// Each row's process CPU per answered request (all threads: server, writer and load generator)
// is printed above it, and the query N / echo ratio of requests/s and of that CPU at the end.
// --only ingest runs (a), (b) and (c) with the experience body (no query library); --only group
// runs (a) alone and --only echo (c) alone, for a profiler; --only writer posts pre-decoded
// experiences to the Service from --connections threads, without HTTP, with synchronous FULL
// and NORMAL (NORMAL has no fsync per commit: the writer thread's CPU bounds it); --only query
// runs (d) with N connections and the echo of the query body alone, for a profiler. --client
// raw loads the query rows (and the echo of the query body) with bench/http_load.h's plain-
// socket client instead of cpp-httplib's (LoadSpec::Client). --plain off: the bblib servers read
// every request with cpp-httplib (HttpOptions::read_plain_requests), for an A/B in one binary.
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "bench/http_bench_library.h"
#include "protocol/json_codec.h"
#include "bench/http_load.h"
#include "protocol/query_json.h"

namespace bblib::bench {
namespace {

struct Args {
  double seconds = 1.5;
  int repeats = 3;
  int connections = 32;
  std::string dir;
  std::string only;  // "", "ingest", "group", "echo", "writer" or "query"
  // The load generator of the query rows (the echo of the query body and the queries).
  LoadSpec::Client client = LoadSpec::Client::kHttplib;
  // HttpOptions::read_plain_requests of the bblib servers (an A/B of the loop's own reading).
  bool plain = true;
};

Args ParseArgs(int argc, char** argv) {
  auto IsOnlyMode = [](const std::string& v) {
    return v == "ingest" || v == "group" || v == "echo" || v == "writer" || v == "query";
  };
  Args args;
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string flag = argv[i];
    std::string value = argv[i + 1];
    if (flag == "--seconds") args.seconds = std::atof(value.c_str());
    else if (flag == "--repeats") args.repeats = std::max(1, std::atoi(value.c_str()));
    else if (flag == "--connections") args.connections = std::max(1, std::atoi(value.c_str()));
    else if (flag == "--dir") args.dir = value;
    else if (flag == "--only" && IsOnlyMode(value)) args.only = value;
    else if (flag == "--plain" && (value == "on" || value == "off")) args.plain = value == "on";
    else if (flag == "--client" && (value == "httplib" || value == "raw")) {
      args.client = value == "raw" ? LoadSpec::Client::kRaw : LoadSpec::Client::kHttplib;
    }
    else {
      std::fprintf(stderr, "usage: http_bench [--seconds S] [--repeats N] [--connections C] "
                           "[--dir DIR] [--only ingest|group|echo|writer|query] [--client httplib|raw] "
                           "[--plain on|off]\n");
      std::exit(2);
    }
  }
  return args;
}

double Median(std::vector<double> values) { return Quantile(values, 0.5); }

// One scenario's results over the repeats.
struct Series {
  std::vector<double> rps, p50, p99;
  std::uint64_t errors = 0;
  std::string first_error;
  void Add(const LoadResult& r) {
    rps.push_back(r.requests_per_second);
    p50.push_back(r.p50_ms);
    p99.push_back(r.p99_ms);
    errors += r.errors;
    if (first_error.empty()) first_error = r.first_error;
  }
};

void PrintRow(const char* name, const LoadResult& r) { PrintLoadRow(name, r); }

// The process's CPU time (user + system, every thread: server, writer and load generator).
double ProcessCpuSeconds() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// RunLoad plus the CPU the whole process spent per answered request during it: on a machine
// shared with other work a steadier figure than requests/s (they compete for the same cores).
// With `service`, also its writer thread's CPU per operation and its estimate of a commit's
// fixed cost (WriteQueue's GatherPolicy).
LoadResult RunLoadCpu(const LoadSpec& spec, std::vector<double>* cpu_us,
                      Service* service = nullptr) {
  double before = ProcessCpuSeconds();
  auto writer_before = service != nullptr ? service->WriterCpu() : std::chrono::nanoseconds{0};
  std::uint64_t ops_before = service != nullptr ? service->WriterOperations() : 0;
  LoadResult r = RunLoad(spec);
  double us = 1e6 * (ProcessCpuSeconds() - before) /
              static_cast<double>(std::max<std::uint64_t>(1, r.requests));
  std::printf("  %-26s cpu %6.1f us per request (all threads)", "", us);
  if (service != nullptr) {
    double writer_us = std::chrono::duration<double, std::micro>(service->WriterCpu() -
                                                                 writer_before).count();
    std::uint64_t ops = service->WriterOperations() - ops_before;
    std::printf(", writer %5.1f us per operation, commit fixed cost %.2f ms",
                writer_us / static_cast<double>(std::max<std::uint64_t>(1, ops)),
                std::chrono::duration<double, std::milli>(service->WriterFixedCost()).count());
  }
  std::printf("\n");
  cpu_us->push_back(us);
  return r;
}

// Experience bodies of repeat `r`: ids r<r>-c<connection>-<sequence>, new in every repeat.
std::function<std::string(int, std::uint64_t)> IngestBodies(int r) {
  return [r](int c, std::uint64_t seq) {
    return ExperienceBody("r" + std::to_string(r) + "-c" + std::to_string(c) + "-" +
                              std::to_string(seq),
                          c, seq);
  };
}

void PrintTarget(const char* what, double value, const char* op, double target) {
  bool met = std::string(op) == ">=" ? value >= target : value < target;
  std::printf("  %-34s %8.3f  (target %s %g)  %s\n", what, value, op, target,
              met ? "met" : "MISSED");
}

// Where a query's server CPU goes, in process and without HTTP: median microseconds of decoding
// the body, answering it (snapshot lookup and retrieval), and encoding the answer.
void PrintQueryPhases(Service& service, const std::string& body) {
  auto schema = service.GetCaseBase("hexapod");
  if (!schema.ok()) return;
  std::vector<double> decode, answer, encode;
  std::size_t bytes = 0;
  for (int i = 0; i < 2000; ++i) {
    auto t0 = std::chrono::steady_clock::now();
    auto request = DecodeQuery(body, *schema);
    auto t1 = std::chrono::steady_clock::now();
    if (!request.ok()) return;
    auto result = service.Query("hexapod", *request);
    auto t2 = std::chrono::steady_clock::now();
    if (!result.ok()) return;
    std::string json = EncodeAnswer(*result, *schema);
    bytes = json.size();
    if (i == 0 && std::getenv("BENCH_DEBUG")) std::printf("%s\n", json.c_str());
    auto t3 = std::chrono::steady_clock::now();
    decode.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    answer.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
    encode.push_back(std::chrono::duration<double, std::micro>(t3 - t2).count());
  }
  std::printf("  query phases in process (median us): decode %.1f, answer %.1f, encode %.1f "
              "(%zu bytes)\n", Median(decode), Median(answer), Median(encode), bytes);
}

// --only writer: `threads` threads each record pre-decoded single experiences through the
// Service for `duration`; prints operations/s and the mean group-commit batch.
void RunWriterOnly(const Args& args, const std::string& dir, SyncMode sync, const char* name) {
  const std::string db = dir + "/writer-" + name + ".db";
  for (const char* suffix : {"", "-wal", "-shm", ".lock"}) std::filesystem::remove(db + suffix);
  BenchServer server(db, sync, 256, 4);
  if (!server.ok() || !AddWalkConfiguration(server)) return;
  auto schema = server.service().GetCaseBase("hexapod");
  if (!schema.ok()) return;
  const int n = args.connections;
  const auto duration = std::chrono::milliseconds(static_cast<long>(args.seconds * 1000));
  // Enough for 30 000 operations/s; a thread that runs out stops early (its count shows it).
  const auto per_thread = static_cast<std::size_t>(30000 * args.seconds / n) + 100;
  for (int r = 0; r < args.repeats; ++r) {
    std::vector<std::vector<Experience>> pools(static_cast<std::size_t>(n));
    for (int c = 0; c < n; ++c) {
      auto& pool = pools[static_cast<std::size_t>(c)];
      pool.reserve(per_thread);
      for (std::size_t seq = 0; seq < per_thread; ++seq) {
        auto batch = DecodeExperiencesJson(
            ExperienceBody("w" + std::to_string(r) + "-c" + std::to_string(c) + "-" +
                               std::to_string(seq),
                           c, seq),
            *schema);
        if (!batch.ok()) return;
        pool.push_back(std::move(batch->items[0].experience));
      }
    }
    std::atomic<std::uint64_t> done{0}, failed{0};
    auto start = std::chrono::steady_clock::now();
    std::vector<std::thread> threads;
    for (int c = 0; c < n; ++c) {
      threads.emplace_back([&, c] {
        auto& pool = pools[static_cast<std::size_t>(c)];
        for (std::size_t i = 0; i < pool.size(); ++i) {
          if (std::chrono::steady_clock::now() - start > duration) break;
          std::vector<ExperienceWrite> writes(1);
          writes[0].experience = std::move(pool[i]);
          auto report = server.service().RecordExperiences("hexapod", std::move(writes));
          (report.ok() && report->stored == 1 ? done : failed).fetch_add(1);
        }
      });
    }
    for (auto& t : threads) t.join();
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
                         .count();
    std::printf("  writer, %-6s %9.0f ops/s  (%llu ops, %llu failed)\n", name,
                static_cast<double>(done.load()) / seconds,
                static_cast<unsigned long long>(done.load()),
                static_cast<unsigned long long>(failed.load()));
  }
  std::printf("  writer, %-6s mean group-commit batch %.1f\n", name, server.MeanBatch());
  server.Stop();
}

// --only ingest|group|echo: the ingest scenarios alone (see the header).
int RunIngestOnly(const Args& args, const std::string& dir, bool own_dir, BenchServer& ingest,
                  BenchServer& naive, EchoServer& echo) {
  const auto duration = std::chrono::milliseconds(static_cast<long>(args.seconds * 1000));
  const int n = args.connections;
  const bool group_only = args.only == "group";
  const bool echo_only = args.only == "echo";
  const std::string experiences = "/v1/casebases/hexapod/experiences";
  Series s_ingest, s_naive, s_echo;
  std::vector<double> cpu_ingest, cpu_echo, cpu_naive;
  for (int r = 0; r < args.repeats; ++r) {
    std::printf("repeat %d\n", r + 1);
    auto ingest_body = IngestBodies(r);
    if (echo_only) {
      LoadResult c =
          RunLoadCpu({echo.port(), "/echo", n, duration, 1'000'000, ingest_body}, &cpu_echo);
      PrintRow("(c) echo, experience body", c);
      continue;
    }
    LoadResult a = RunLoadCpu({ingest.port(), experiences, n, duration, 1'000'000, ingest_body},
                              &cpu_ingest, &ingest.service());
    PrintRow("(a) ingest, group commit", a);
    s_ingest.Add(a);
    if (group_only) continue;
    LoadResult b = RunLoadCpu({naive.port(), experiences, n, duration, 1'000'000, ingest_body},
                              &cpu_naive, &naive.service());
    PrintRow("(b) ingest, naive", b);
    s_naive.Add(b);
    LoadResult c =
        RunLoadCpu({echo.port(), "/echo", n, duration, 1'000'000, ingest_body}, &cpu_echo);
    PrintRow("(c) echo, experience body", c);
    s_echo.Add(c);
  }
  if (echo_only) return 0;
  std::printf("medians over %d repeats\n", args.repeats);
  std::printf("  (a) ingest, group commit   %9.0f req/s  p50 %7.3f ms  p99 %7.3f ms  cpu %.1f us\n",
              Median(s_ingest.rps), Median(s_ingest.p50), Median(s_ingest.p99),
              Median(cpu_ingest));
  std::printf("  mean group-commit batch: %.1f operations\n", ingest.MeanBatch());
  std::uint64_t errors = s_ingest.errors;
  if (!group_only) {
    std::printf("  (b) ingest, naive          %9.0f req/s  p50 %7.3f ms  p99 %7.3f ms\n",
                Median(s_naive.rps), Median(s_naive.p50), Median(s_naive.p99));
    std::printf("  (c) echo, experience body  %9.0f req/s  p50 %7.3f ms  p99 %7.3f ms  cpu %.1f us\n",
                Median(s_echo.rps), Median(s_echo.p50), Median(s_echo.p99), Median(cpu_echo));
    std::printf("targets\n");
    PrintTarget("ingest / naive", Median(s_ingest.rps) / Median(s_naive.rps), ">=", 3);
    PrintTarget("ingest / echo", Median(s_ingest.rps) / Median(s_echo.rps), ">=", 0.5);
    errors += s_naive.errors + s_echo.errors;
  }
  ingest.Stop();
  naive.Stop();
  if (own_dir) std::filesystem::remove_all(dir);
  return errors == 0 ? 0 : 1;
}

int Run(const Args& args) {
  namespace fs = std::filesystem;
  std::string dir = args.dir;
  bool own_dir = dir.empty();
  if (own_dir) dir = (fs::temp_directory_path() / ("bblib-http-bench-" +
                                                  std::to_string(::getpid()))).string();
  fs::create_directories(dir);
  const auto duration = std::chrono::milliseconds(static_cast<long>(args.seconds * 1000));
  const int n = args.connections;
  const auto threads = static_cast<std::size_t>(n);  // one worker per keep-alive connection

  FsyncTime fsync = MeasureFsync(dir, 200);
  std::printf("http_bench: %d connections, server pool %zu threads, %.1f s per run, %d repeats, "
              "libraries in %s\n", n, threads, args.seconds, args.repeats, dir.c_str());
  std::printf("  fsync of a 4 KiB append: median %.3f ms (fdatasync %.3f ms)\n", fsync.fsync_ms,
              fsync.fdatasync_ms);

  // The servers: group commit, naive (one commit per request), echo, and the query library.
  // The ingest libraries start empty (a rerun in the same --dir would post duplicates).
  for (const char* name : {"/ingest.db", "/naive.db"}) {
    for (const char* suffix : {"", "-wal", "-shm", ".lock"}) {
      fs::remove(dir + name + suffix);
    }
  }
  BenchServer ingest(dir + "/ingest.db", SyncMode::kFull, /*max_batch=*/256, threads, args.plain);
  BenchServer naive(dir + "/naive.db", SyncMode::kFull, /*max_batch=*/1, threads, args.plain);
  EchoServer echo(threads, HttpOptions{}.keep_alive_max, HttpOptions{}.keep_alive_timeout_s);
  if (!ingest.ok() || !naive.ok() || !AddWalkConfiguration(ingest) ||
      !AddWalkConfiguration(naive)) {
    std::fprintf(stderr, "http_bench: cannot start the ingest servers\n");
    return 1;
  }
  if (args.only == "writer") {
    RunWriterOnly(args, dir, SyncMode::kFull, "full");
    RunWriterOnly(args, dir, SyncMode::kNormal, "normal");
    return 0;
  }
  if (!args.only.empty() && args.only != "query") return RunIngestOnly(args, dir, own_dir, ingest, naive, echo);
  auto build_start = std::chrono::steady_clock::now();
  const std::string query_db = dir + "/query.db";
  const std::string query_body = QueryBody();
  const std::string queries = "/v1/casebases/hexapod/query";
  auto query_of = [&query_body](int, std::uint64_t) { return query_body; };
  // A query row's load: `args.client` for the echo of the query body and the queries alike,
  // with the process's CPU per answered request (printed above the row, appended to `cpu_us`).
  auto query_load = [&args](int port, const std::string& path, int connections,
                            std::chrono::milliseconds time,
                            std::function<std::string(int, std::uint64_t)> body,
                            std::vector<double>* cpu_us) {
    LoadSpec spec{port, path, connections, time, 1'000'000, std::move(body)};
    spec.client = args.client;
    return RunLoadCpu(spec, cpu_us);
  };
  {
    BenchServer building(query_db, SyncMode::kNormal, 256, threads);
    if (!building.ok() || !BuildQueryLibrary(building, 10, 1000)) {
      std::fprintf(stderr, "http_bench: cannot build the query library\n");
      return 1;
    }
    std::printf("  query library: %lld evaluations, built in %.1f s\n",
                static_cast<long long>(building.Evaluations()),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start)
                    .count());
    // Diagnostic: the snapshot as the writer's deltas left it (before a restart).
    LoadResult before = RunLoad({building.port(), queries, 1, duration / 2, 1'000'000, query_of});
    PrintRow("query before a restart", before);
  }
  // Diagnostic: the same query without prefer_real (query/exact.cc's admitted() scans every
  // slot of a configuration for a real twin of each sim slot: quadratic in its evaluations).
  std::string no_prefer = query_body;
  no_prefer.replace(no_prefer.find("\"prefer_real\": true"), 19, "\"prefer_real\": false");
  auto no_prefer_of = [&no_prefer](int, std::uint64_t) { return no_prefer; };
  // The figures below: a server started on the existing library (snapshots built at Open).
  BenchServer query(query_db, SyncMode::kNormal, 256, threads, args.plain);
  if (!query.ok()) return 1;
  PrintQueryPhases(query.service(), query_body);
  if (std::getenv("BENCH_PHASES")) {  // only the phases, repeated, for a profiler
    for (int i = 0; i < 10; ++i) PrintQueryPhases(query.service(), query_body);
    return 0;
  }

  Series s_ingest, s_naive, s_echo_ingest, s_echo_query, s_query1, s_query32;
  std::vector<double> cpu_ingest, cpu_naive, cpu_echo;
  // CPU per request (all threads) of the query rows: the echo of the query body, 1 and N
  // connections, the prefer_real false rows (one vector for both).
  std::vector<double> cpu_echo_query, cpu_query1, cpu_query32, cpu_no_prefer;
  const std::string experiences = "/v1/casebases/hexapod/experiences";
  // query N / echo over the repeats, requests/s and CPU per request: on 2 shared cores both
  // rows are CPU-bound, so the CPU ratio is the steadier figure of the two.
  auto print_query_ratios = [&] {
    std::printf("  cpu per request (all threads): echo of the query body %.1f us, query N %.1f us "
                "(query N / echo %.3f)\n",
                Median(cpu_echo_query), Median(cpu_query32),
                Median(cpu_query32) / std::max(1e-9, Median(cpu_echo_query)));
  };
  if (args.only == "query") {
    for (int r = 0; r < args.repeats; ++r) {
      LoadResult cq = query_load(echo.port(), "/echo", n, duration, query_of, &cpu_echo_query);
      PrintRow("(c) echo, query body", cq);
      s_echo_query.Add(cq);
      LoadResult dn = query_load(query.port(), queries, n, duration, query_of, &cpu_query32);
      PrintRow("(d) query, N connections", dn);
      s_query32.Add(dn);
    }
    std::printf("medians over %d repeats\n", args.repeats);
    std::printf("  (c) echo, query body       %9.0f req/s  p50 %7.3f ms  p99 %7.3f ms\n",
                Median(s_echo_query.rps), Median(s_echo_query.p50), Median(s_echo_query.p99));
    std::printf("  (d) query, N connections   %9.0f req/s  p50 %7.3f ms  p99 %7.3f ms\n",
                Median(s_query32.rps), Median(s_query32.p50), Median(s_query32.p99));
    print_query_ratios();
    PrintTarget("query N / echo", Median(s_query32.rps) / Median(s_echo_query.rps), ">=", 0.7);
    return s_echo_query.errors + s_query32.errors == 0 ? 0 : 1;
  }
  for (int r = 0; r < args.repeats; ++r) {
    std::printf("repeat %d\n", r + 1);
    auto ingest_body = IngestBodies(r);
    LoadResult a = RunLoadCpu({ingest.port(), experiences, n, duration, 1'000'000, ingest_body},
                              &cpu_ingest, &ingest.service());
    PrintRow("(a) ingest, group commit", a);
    s_ingest.Add(a);
    LoadResult b = RunLoadCpu({naive.port(), experiences, n, duration, 1'000'000, ingest_body},
                              &cpu_naive, &naive.service());
    PrintRow("(b) ingest, naive", b);
    s_naive.Add(b);
    LoadResult c =
        RunLoadCpu({echo.port(), "/echo", n, duration, 1'000'000, ingest_body}, &cpu_echo);
    PrintRow("(c) echo, experience body", c);
    s_echo_ingest.Add(c);
    LoadResult cq = query_load(echo.port(), "/echo", n, duration, query_of, &cpu_echo_query);
    PrintRow("(c) echo, query body", cq);
    s_echo_query.Add(cq);
    LoadResult d1 = query_load(query.port(), queries, 1, duration, query_of, &cpu_query1);
    PrintRow("(d) query, 1 connection", d1);
    s_query1.Add(d1);
    LoadResult dn = query_load(query.port(), queries, n, duration, query_of, &cpu_query32);
    PrintRow("(d) query, N connections", dn);
    s_query32.Add(dn);
    PrintRow("query, prefer_real false, 1",
             query_load(query.port(), queries, 1, duration / 2, no_prefer_of, &cpu_no_prefer));
    PrintRow("query, prefer_real false, N",
             query_load(query.port(), queries, n, duration / 2, no_prefer_of, &cpu_no_prefer));
  }

  std::printf("medians over %d repeats\n", args.repeats);
  auto row = [](const char* name, const Series& s) {
    std::printf("  %-26s %9.0f req/s  p50 %7.3f ms  p99 %7.3f ms  errors %llu\n", name,
                Median(s.rps), Median(s.p50), Median(s.p99),
                static_cast<unsigned long long>(s.errors));
  };
  row("(a) ingest, group commit", s_ingest);
  row("(b) ingest, naive", s_naive);
  row("(c) echo, experience body", s_echo_ingest);
  row("(c) echo, query body", s_echo_query);
  row("(d) query, 1 connection", s_query1);
  row("(d) query, N connections", s_query32);
  std::printf("  mean group-commit batch: %.1f operations (naive %.1f)\n", ingest.MeanBatch(),
              naive.MeanBatch());
  std::printf("  cpu per request (all threads): ingest %.1f us, naive %.1f us, echo %.1f us\n",
              Median(cpu_ingest), Median(cpu_naive), Median(cpu_echo));
  print_query_ratios();
  std::printf("  cpu per request (all threads): query 1 connection %.1f us\n", Median(cpu_query1));
  std::printf("targets\n");
  PrintTarget("ingest / naive", Median(s_ingest.rps) / Median(s_naive.rps), ">=", 3);
  PrintTarget("ingest / echo", Median(s_ingest.rps) / Median(s_echo_ingest.rps), ">=", 0.5);
  PrintTarget("query N / echo", Median(s_query32.rps) / Median(s_echo_query.rps), ">=", 0.7);
  PrintTarget("query p50, 1 connection (ms)", Median(s_query1.p50), "<", 0.5);
  PrintTarget("query p99, N connections (ms)", Median(s_query32.p99), "<", 10);
  std::uint64_t errors = s_ingest.errors + s_naive.errors + s_echo_ingest.errors +
                         s_echo_query.errors + s_query1.errors + s_query32.errors;
  ingest.Stop();
  naive.Stop();
  query.Stop();
  if (own_dir) fs::remove_all(dir);
  return errors == 0 ? 0 : 1;
}

}  // namespace
}  // namespace bblib::bench

int main(int argc, char** argv) {
  return bblib::bench::Run(bblib::bench::ParseArgs(argc, argv));
}
