// An operator run against a real server on 127.0.0.1: the `bblib serve` binary of this build
// on an OS-chosen port with a temporary library. Every cycle is stored; a rerun with the same
// seed posts the same experience_ids and is all duplicates.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "sim_runner/configuration_file.h"
#include "sim_runner/http_sink.h"
#include "sim_runner/operator_profile.h"
#include "sim_runner/simulation.h"
#include "tests/testing/temp_dir.h"

extern char** environ;

namespace bblib::sim {
namespace {

// `bblib serve` as a child process, stopped with SIGTERM.
class ServerProcess {
 public:
  explicit ServerProcess(const testing::TempDir& dir) {
    const std::string binary = std::string(BBLIB_BIN_DIR) + "/bblib";
    const std::string db = dir.File("lib.db"), port_file = dir.File("port");
    std::vector<std::string> args = {binary, "serve", "--db", db, "--port", "0",
                                     "--port-file", port_file, "--no-log"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, binary.c_str(), nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
    for (int i = 0; i < 100 && pid_ > 0 && port_ == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      std::ifstream in(port_file);
      in >> port_;
    }
  }
  ~ServerProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
  }
  int port() const { return port_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
};

TEST(HttpSinkTest, OperatorRunIsRecordedByARealServerAndARerunIsAllDuplicates) {
  if (!std::filesystem::exists(std::string(BBLIB_BIN_DIR) + "/bblib"))
    GTEST_SKIP() << "bblib (the server) is not built in this build directory";
  testing::TempDir dir;
  ServerProcess server(dir);
  ASSERT_GT(server.port(), 0) << "the server did not start";
  OdeThreadScope ode;
  Result<Course> course = LoadCourse(*ResolveDataFile("transfer", "courses"));
  ASSERT_TRUE(course.ok());
  auto run = [&]() {
    Result<std::unique_ptr<HttpSink>> sink =
        HttpSink::Open("http://127.0.0.1:" + std::to_string(server.port()), "");
    EXPECT_TRUE(sink.ok()) << sink.status().ToString();
    SimulationOptions options;
    options.max_time = 20;
    options.source = "transfer_op3";
    auto op = OperatorProfile::Create("op3", options.source, 1);
    Simulation sim(*course, options);
    Result<RunResult> r = sim.Run(**op, sink->get());
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return std::tuple{static_cast<long>(r->cycles.size()), (*sink)->stored(),
                      (*sink)->duplicates()};
  };
  const auto [cycles, stored, duplicates] = run();
  EXPECT_GE(cycles, 3);
  EXPECT_EQ(stored, cycles);
  EXPECT_EQ(duplicates, 0);
  const auto [cycles2, stored2, duplicates2] = run();
  EXPECT_EQ(cycles2, cycles);
  EXPECT_EQ(stored2, 0);
  EXPECT_EQ(duplicates2, cycles);
}

TEST(HttpSinkTest, NoServerIsUnavailableNamingTheUrl) {
  Result<std::unique_ptr<HttpSink>> sink = HttpSink::Open("http://127.0.0.1:9", "");
  ASSERT_FALSE(sink.ok());
  EXPECT_EQ(sink.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(sink.status().message().find("127.0.0.1:9"), std::string::npos)
      << sink.status().ToString();
}

}  // namespace
}  // namespace bblib::sim
