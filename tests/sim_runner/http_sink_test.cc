// An operator run against a real server on 127.0.0.1: the `bblib serve` binary of this build
// on an OS-chosen port with a temporary library. Every cycle is stored; a rerun with the same
// seed posts the same experience_ids and is all duplicates.
#include "sim_runner/http_sink.h"

#include <gtest/gtest.h>

#include "sim_runner/configuration_file.h"
#include "sim_runner/operator_profile.h"
#include "sim_runner/simulation.h"
#include "tests/sim_runner/server_process.h"
#include "tests/testing/temp_dir.h"

namespace bblib::sim {
namespace {

using testing::ServeProcess;

TEST(HttpSinkTest, OperatorRunIsRecordedByARealServerAndARerunIsAllDuplicates) {
  if (!test_server::ServerBuilt())
    GTEST_SKIP() << "bblib (the server) is not built in this build directory";
  testing::TempDir dir;
  ServeProcess server(test_server::ServerOptions(dir.File("lib.db")));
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
