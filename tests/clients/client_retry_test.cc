// The C++ client's retries, against real sockets: a port nobody listens on (refused at once),
// a server that comes up on that port during the backoff, and a server answering 503.
#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <thread>

#include "tests/clients/client_helpers.h"

namespace bblib {
namespace {

using testing::Detail;
using testing::MakeExperience;
using testing::TestServer;
using Clock = std::chrono::steady_clock;

client::ClientOptions FastRetries(int port, int retries, int backoff_ms, int max_backoff_ms) {
  client::ClientOptions options;
  options.url = "http://127.0.0.1:" + std::to_string(port);
  options.retries = retries;
  options.backoff = std::chrono::milliseconds(backoff_ms);
  options.max_backoff = std::chrono::milliseconds(max_backoff_ms);
  options.timeout = std::chrono::milliseconds(2000);
  return options;
}

double MillisSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// A port that was just listened on and is closed now.
int ClosedPort() {
  TestServer server;
  int port = server.port();
  server.Shutdown();
  return port;
}

TEST(ClientRetryTest, RefusedConnectionIsUnavailableAfterBoundedRetries) {
  int port = ClosedPort();
  auto c = client::Client::Create(FastRetries(port, 3, 20, 1000));
  ASSERT_TRUE(c.ok());
  Schema schema = ReferenceHexapodSchema();
  auto start = Clock::now();
  auto write = (*c)->RecordExperiences("hexapod", schema, {MakeExperience(schema, "r1", 45)});
  double elapsed = MillisSince(start);
  EXPECT_EQ(write.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(write.status().message().find("http://127.0.0.1:" + std::to_string(port)),
            std::string::npos)
      << write.status().ToString();
  EXPECT_EQ(Detail(write.status(), "attempts"), "4");
  EXPECT_GE(elapsed, 20 + 40 + 80);  // three waits of the doubling backoff
  EXPECT_LT(elapsed, 5000);
  // Reads are retried too; other writes are sent once.
  EXPECT_EQ(Detail((*c)->GetHealth().status(), "attempts"), "4");
  auto put = (*c)->PutBehavior("hexapod", testing::PatternBehavior());
  EXPECT_EQ(put.status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(Detail(put.status(), "attempts"), "1");
}

TEST(ClientRetryTest, ServerComingUpDuringTheBackoffGetsTheBatchOnce) {
  testing::TempDir dir;
  std::string db = dir.File("lib.db");
  int port = 0;
  {
    TestServer first({}, {}, db);
    port = first.port();
  }
  // The library reopened and served on the same port 300 ms after the client starts trying.
  Metrics metrics;
  std::unique_ptr<Service> service;
  std::unique_ptr<HttpServer> http;
  std::promise<Status> bound;  // set once the server listens (or failed to)
  std::thread starter([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ServiceOptions service_options;
    service_options.db = db;
    auto opened = Service::Open(service_options, &metrics);
    if (!opened.ok()) return bound.set_value(opened.status());
    service = std::move(opened).value();
    HttpOptions options;
    options.port = port;
    options.log_requests = false;
    http = std::make_unique<HttpServer>(service.get(), &metrics, options);
    auto listening = http->Bind();
    if (!listening.ok()) return bound.set_value(listening.status());
    bound.set_value(Status::Ok());
    (void)http->Serve();
  });
  std::future<Status> listening = bound.get_future();
  Schema schema = ReferenceHexapodSchema();
  client::ConfigurationDefinition walk{testing::WalkConfiguration(), {testing::PatternBehavior()}};
  auto c = client::Client::Create(FastRetries(port, 10, 50, 400));
  ASSERT_TRUE(c.ok());
  auto start = Clock::now();
  auto stored = (*c)->RecordExperiences(
      "hexapod", schema, {MakeExperience(schema, "u1", 45), MakeExperience(schema, "u2", 46)},
      {walk});
  double elapsed = MillisSince(start);
  Status started = listening.get();
  if (started.ok()) {
    // Serve() may not have started listening yet when the client gave up: wait (bounded).
    for (int i = 0; i < 500 && !http->running(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  auto stop = [&] {
    if (started.ok()) http->Stop();
    starter.join();
    if (service) service->Stop();
  };
  if (!started.ok() || !stored.ok()) stop();
  ASSERT_TRUE(started.ok()) << started.ToString();
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  EXPECT_EQ(stored->stored, 2);
  EXPECT_GE(elapsed, 250);
  EXPECT_EQ(service->Count("hexapod")->experiences, 2);
  auto again = (*c)->RecordExperiences("hexapod", schema, {MakeExperience(schema, "u1", 45)});
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->duplicates, 1);
  stop();
}

TEST(ClientRetryTest, ServerAnswering503IsRetriedThenReported) {
  TestServer server;
  auto c = testing::Connect(server, FastRetries(server.port(), 2, 10, 100));
  Schema schema = *c->GetCaseBase("hexapod");
  server.service().Stop();  // the writer is gone: every write answers 503
  auto start = Clock::now();
  auto write = c->RecordExperiences("hexapod", schema, {MakeExperience(schema, "s1", 45)});
  EXPECT_GE(MillisSince(start), 10 + 20);
  EXPECT_EQ(write.status().code(), StatusCode::kUnavailable) << write.status().ToString();
  EXPECT_EQ(Detail(write.status(), "http_status"), "503");
  EXPECT_EQ(Detail(write.status(), "attempts"), "3");
  EXPECT_FALSE(write.status().message().empty());
  auto put = c->PutBehavior("hexapod", testing::PatternBehavior());
  EXPECT_EQ(put.status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(Detail(put.status(), "attempts"), "1");
}

TEST(ClientRetryTest, IdleKeepAliveConnectionClosedByTheServerIsReopened) {
  TestServer server;  // closes keep-alive connections idle for 1 s
  auto c = testing::Connect(server, FastRetries(server.port(), 0, 10, 10));
  ASSERT_TRUE(c->GetHealth().ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  // A write that is never retried still goes through on a fresh connection.
  auto put = c->PutBehavior("hexapod", testing::PatternBehavior());
  ASSERT_TRUE(put.ok()) << put.status().ToString();
  EXPECT_TRUE(put->created);
}

}  // namespace
}  // namespace bblib
