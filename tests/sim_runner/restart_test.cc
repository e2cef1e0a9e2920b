// The runner survives a server restart (issue 5): during an operator run the server is killed
// with SIGKILL after the third acknowledged experience and started again 1.5 s later on the
// same port and library file. The HTTP sink retries with the same experience ids, so the
// library ends with exactly one experience per cycle of the run: nothing acknowledged is lost,
// nothing is stored twice.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "clients/cpp/client.h"
#include "sim_runner/configuration_file.h"
#include "sim_runner/http_sink.h"
#include "sim_runner/operator_profile.h"
#include "sim_runner/simulation.h"
#include "tests/sim_runner/server_process.h"
#include "tests/testing/temp_dir.h"

namespace bblib::sim {
namespace {

using testing::ServeProcess;

// Passes every experience to the HTTP sink; after the `kill_after`-th it kills the server and
// restarts it from another thread after `down`.
class CrashingServerSink : public ExperienceSink {
 public:
  CrashingServerSink(HttpSink* sink, ServeProcess* server, int kill_after,
                     std::chrono::milliseconds down)
      : sink_(sink), server_(server), kill_after_(kill_after), down_(down) {}
  ~CrashingServerSink() override {
    if (restarter_.joinable()) restarter_.join();
  }
  Status Write(const ExperienceRecord& record) override {
    BBLIB_RETURN_IF_ERROR(sink_->Write(record));
    if (++written_ == kill_after_) {
      server_->Kill();
      restarter_ = std::thread([this] {
        std::this_thread::sleep_for(down_);
        restarted_ = server_->Restart();
      });
    }
    return Status::Ok();
  }
  Status Flush() override { return sink_->Flush(); }
  void Join() {
    if (restarter_.joinable()) restarter_.join();
  }
  bool restarted() const { return restarted_; }
  int written() const { return written_; }

 private:
  HttpSink* sink_;
  ServeProcess* server_;
  int kill_after_;
  std::chrono::milliseconds down_;
  int written_ = 0;
  std::atomic<bool> restarted_{false};
  std::thread restarter_;
};

TEST(RestartTest, AKilledAndRestartedServerEndsWithExactlyOneExperiencePerCycle) {
  if (!test_server::ServerBuilt()) GTEST_SKIP() << "bblib (the server) is not built here";
  bblib::testing::TempDir dir;
  ServeProcess server(test_server::ServerOptions(dir.File("lib.db")));
  ASSERT_TRUE(server.running() && server.port() > 0);
  const std::string url = server.url();
  Result<std::unique_ptr<HttpSink>> http = HttpSink::Open(url, "");
  ASSERT_TRUE(http.ok()) << http.status().ToString();
  CrashingServerSink sink(http->get(), &server, 3, std::chrono::milliseconds(1500));
  OdeThreadScope ode;
  SimulationOptions options;
  options.max_time = 45;
  options.source = "flat_op4";
  auto op = OperatorProfile::Create("op4", options.source, 1);  // a new configuration a cycle
  ASSERT_TRUE(op.ok());
  Simulation sim(*LoadCourse(*ResolveDataFile("flat", "courses")), options);
  Result<RunResult> run = sim.Run(**op, &sink);
  sink.Join();
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  ASSERT_TRUE(sink.restarted()) << "the server did not come back on port " << server.port();
  EXPECT_EQ(server.port(), std::stoi(url.substr(url.rfind(':') + 1))) << "same port";
  const long cycles = static_cast<long>(run->cycles.size());
  ASSERT_GT(cycles, 5) << "cycles after the restart";
  EXPECT_EQ(sink.written(), cycles) << "every cycle was acknowledged";
  EXPECT_EQ((*http)->stored() + (*http)->duplicates(), cycles);
  EXPECT_EQ(test_server::ServerExperiences(url), cycles) << "none lost, none twice";

  // Every cycle's evaluation is there: the n of the evaluations add up to the cycles.
  client::ClientOptions client_options;
  client_options.url = url;
  auto c = client::Client::Create(client_options);
  auto schema = (*c)->GetCaseBase("hexapod");
  ASSERT_TRUE(schema.ok());
  std::int64_t n = 0;
  client::EvaluationFilter filter;
  for (;;) {
    auto page = (*c)->ListEvaluations("hexapod", *schema, filter);
    ASSERT_TRUE(page.ok()) << page.status().ToString();
    for (const auto& e : page->evaluations) n += e.stats.n;
    if (page->next_offset < 0) break;
    filter.offset = page->next_offset;
  }
  EXPECT_EQ(n, cycles);
}

}  // namespace
}  // namespace bblib::sim
