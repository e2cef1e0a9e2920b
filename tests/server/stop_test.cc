// HttpServer::Stop while a small pool is saturated: keep-alive clients hold every worker (one
// holds it with a half-sent body), more connections wait for one, so answers end their
// connections (ConnectionServer, server/http_connection.h) when Stop comes (docs/server.md, "Slow clients,
// saturated pools, shutdown"). Checked: the stop takes under 2 s, no client hangs, every answer
// is complete and valid (none cut short), every committed write is answered and every
// acknowledged one is in the library after reopening.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "storage/store.h"
#include "tests/server/server_fixture.h"
#include "tests/testing/read_only_store.h"

namespace bblib {
namespace {

using json = nlohmann::json;
using testing::RawConnection;
using testing::TestServer;
using Clock = std::chrono::steady_clock;

constexpr int kWriters = 6;  // keep-alive clients posting experiences
constexpr int kReaders = 2;  // keep-alive clients listing evaluations
constexpr const char* kExperiences = "/v1/casebases/hexapod/experiences";

// One answer as a client read it off its connection.
struct Answer {
  int status = 0;
  std::string headers;  // the status line and header lines, each ending in CRLF
  std::string body;
  bool complete = false;  // the header block and Content-Length bytes of body, nothing more
};

Answer Parse(const std::string& raw) {
  Answer a;
  const std::size_t end = raw.find("\r\n\r\n");
  if (end == std::string::npos || raw.rfind("HTTP/1.1 ", 0) != 0) return a;
  a.status = std::atoi(raw.c_str() + 9);
  a.headers = raw.substr(0, end + 2);
  a.body = raw.substr(end + 4);
  const std::size_t field = a.headers.find("\r\nContent-Length: ");
  if (field == std::string::npos) return a;  // the server sends a length with every answer
  a.complete = a.body.size() == std::strtoul(a.headers.c_str() + field + 18, nullptr, 10);
  return a;
}

bool HasHeader(const Answer& a, const std::string& line) {
  return a.headers.find("\r\n" + line + "\r\n") != std::string::npos;
}

// Why `a` is not a complete, valid answer (empty when it is): to a post, the report of one
// stored experience (201); to a listing, a page of evaluations (200); to either, a 503 with
// Retry-After and the error body.
std::string Invalid(const Answer& a, bool post) {
  if (!a.complete) return "incomplete answer";
  const json body = json::parse(a.body, nullptr, false);
  if (body.is_discarded() || !body.is_object()) return "the body is not a JSON object";
  if (a.status == 503) {
    if (!HasHeader(a, "Retry-After: 1")) return "a 503 without Retry-After";
    if (!body.contains("error") || body["error"].value("code", "") != "unavailable") {
      return "a 503 without the error body";
    }
    return "";
  }
  if (post) {
    if (a.status != 201 || body.value("stored", -1) != 1 || body.value("duplicates", -1) != 0 ||
        !body["evaluations"].is_array() || body["evaluations"].size() != 1) {
      return "not the report of one stored experience";
    }
  } else if (a.status != 200 || !body["evaluations"].is_array()) {
    return "not a page of evaluations";
  }
  return "";
}

std::string PostRequest(const std::string& host, const std::string& body) {
  return "POST " + std::string(kExperiences) + " HTTP/1.1\r\n" + host +
         "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
         "\r\n\r\n" + body;
}

// What the clients saw, per client and merged.
struct Tally {
  std::set<std::string> sent, acknowledged;  // experience ids
  std::vector<std::string> problems;         // hangs, wrong or malformed answers
  std::vector<std::string> cut;              // answers the server ended before their end
  int answers = 0, after_stop = 0, unavailable = 0, closed_after_answer = 0, unanswered = 0;

  void Add(const Tally& t) {
    sent.insert(t.sent.begin(), t.sent.end());
    acknowledged.insert(t.acknowledged.begin(), t.acknowledged.end());
    problems.insert(problems.end(), t.problems.begin(), t.problems.end());
    cut.insert(cut.end(), t.cut.begin(), t.cut.end());
    answers += t.answers;
    after_stop += t.after_stop;
    unavailable += t.unavailable;
    closed_after_answer += t.closed_after_answer;
    unanswered += t.unanswered;
  }
};

// Sorts what a client read into `tally`; false when the connection is done.
bool Count(const std::string& raw, bool closed, bool post, Tally* tally, Answer* answer) {
  if (raw.empty()) {
    if (closed) {
      ++tally->unanswered;  // closed without a byte of answer
    } else {
      tally->problems.push_back("neither an answer nor a close within 5 s");
    }
    return false;
  }
  *answer = Parse(raw);
  if (!answer->complete && closed) {
    tally->cut.push_back(raw.substr(0, 300));
    return false;
  }
  if (std::string why = Invalid(*answer, post); !why.empty()) {
    tally->problems.push_back(why + ": " + raw.substr(0, 300));
    return false;
  }
  ++tally->answers;
  return true;
}

// A client that sends requests on one keep-alive connection, reconnects when the server ends it,
// and stops when it can no longer connect (the listening socket is closed).
void RunClient(int port, int client, bool writer, const std::atomic<bool>& stopping,
               std::atomic<int>* acknowledged, Tally* tally) {
  const std::string host = "Host: 127.0.0.1:" + std::to_string(port) + "\r\n";
  int n = 0;
  for (bool connected = true; connected;) {
    RawConnection connection(port);
    connected = connection.connected();
    while (connected) {
      const std::string id = "w" + std::to_string(client) + "-" + std::to_string(n++);
      if (writer) tally->sent.insert(id);
      const std::string request =
          writer ? PostRequest(host, testing::ExperienceJson(id, 30.0 + n % 40))
                 : "GET /v1/casebases/hexapod/evaluations HTTP/1.1\r\n" + host + "\r\n";
      if (!connection.Send(request)) break;
      bool closed = false;
      const std::string raw = connection.ReadAnswer(&closed, std::chrono::seconds(5));
      Answer answer;
      if (!Count(raw, closed, writer, tally, &answer)) break;
      if (stopping.load()) ++tally->after_stop;
      if (answer.status == 503) {
        ++tally->unavailable;
      } else if (writer) {
        tally->acknowledged.insert(id);
        acknowledged->fetch_add(1);
      }
      if (HasHeader(answer, "Connection: close")) {
        ++tally->closed_after_answer;
        break;  // reconnect
      }
    }
  }
}

// The experience ids in the library at `db`, opened read-only after the server released it.
std::set<std::string> StoredIds(const std::string& db) {
  std::set<std::string> ids;
  auto store = testing::OpenReadOnly(db);
  EXPECT_TRUE(store.ok()) << store.status().ToString();
  if (!store.ok()) return ids;
  auto content = (*store)->Read("hexapod");
  EXPECT_TRUE(content.ok()) << content.status().ToString();
  if (!content.ok()) return ids;
  for (const auto& casebase : content->casebases) {
    for (const auto& e : casebase.experiences) ids.insert(e.experience_id);
  }
  return ids;
}

// One stop under load, on a fresh server: three workers, one held by a body that never
// completes, eight keep-alive clients, stopped about 300 ms into the load.
struct StopRound {
  Tally clients;  // the eight, and the cut body's client
  std::chrono::milliseconds stop_took{0}, clients_took{0};
  std::set<std::string> stored;  // experience ids after reopening
};

void RunStopRound(StopRound* out) {
  HttpOptions options;
  options.threads = 3;
  TestServer server(options);
  {
    auto setup = server.Client();
    auto behavior =
        setup.Post("/v1/casebases/hexapod/behaviors", testing::kPatternJson, "application/json");
    ASSERT_TRUE(behavior && behavior->status == 201);
    auto walk =
        setup.Post("/v1/casebases/hexapod/configurations", testing::kWalkJson, "application/json");
    ASSERT_TRUE(walk && walk->status == 201);
  }
  // Headers and most of the body: a worker reads them and waits in recv for the rest.
  const std::string host = "Host: 127.0.0.1:" + std::to_string(server.port()) + "\r\n";
  const std::string request = PostRequest(host, testing::ExperienceJson("cut", 40.0));
  RawConnection cut(server.port());
  ASSERT_TRUE(cut.connected());
  ASSERT_TRUE(cut.Send(request.substr(0, request.size() - 100)));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));

  std::atomic<bool> stopping{false};
  std::atomic<int> acknowledged{0};
  std::vector<Tally> tallies(kWriters + kReaders);
  std::vector<std::thread> clients;
  for (int c = 0; c < kWriters + kReaders; ++c) {
    clients.emplace_back(RunClient, server.port(), c, c < kWriters, std::cref(stopping),
                         &acknowledged, &tallies[static_cast<std::size_t>(c)]);
  }
  const auto load_start = Clock::now();
  while (acknowledged.load() < 30 && Clock::now() - load_start < std::chrono::seconds(5)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stopping.store(true);
  const auto stop_start = Clock::now();
  server.Shutdown();  // HttpServer::Stop, the workers' end, then the service's
  using std::chrono::duration_cast;
  using std::chrono::milliseconds;
  out->stop_took = duration_cast<milliseconds>(Clock::now() - stop_start);
  for (auto& client : clients) client.join();
  out->clients_took = duration_cast<milliseconds>(Clock::now() - stop_start);
  for (const Tally& t : tallies) out->clients.Add(t);
  // The cut body: its connection's reads are shut down, so it gets no answer (cpp-httplib writes
  // none to such a socket) and nothing of it was done; an answer, if one came, must be a 503.
  bool closed = false;
  const std::string raw = cut.ReadAnswer(&closed, std::chrono::seconds(1));
  Answer answer;
  if (Count(raw, closed, true, &out->clients, &answer)) {
    if (answer.status == 503) {
      ++out->clients.unavailable;
    } else {
      out->clients.problems.push_back("the cut body was answered " + raw.substr(0, 300));
    }
  }
  out->stored = StoredIds(server.db());
}

std::string Describe(const StopRound& r) {
  const Tally& t = r.clients;
  return std::to_string(t.answers) + " answers (" + std::to_string(t.after_stop) +
         " after Stop began, " + std::to_string(t.unavailable) + " 503, " +
         std::to_string(t.closed_after_answer) + " closing), " + std::to_string(t.cut.size()) +
         " cut, " + std::to_string(t.unanswered) + " unanswered, " +
         std::to_string(static_cast<long>(r.stored.size()) -
                        static_cast<long>(t.acknowledged.size())) +
         " stored unacknowledged; stop " + std::to_string(r.stop_took.count()) + " ms";
}

// The stop is bounded, no client waits it out, every answer is whole and valid (none cut short:
// "finish in-flight requests"), every write the server committed was answered and every
// acknowledged one is in the library, with nothing but what was sent; the cut body is not
// stored. Before session 11's fix (ConnectionWatch::CloseForStop, HttpServer::Stop waiting for
// closing answers) 0-2 committed writes per round went unanswered and answers were cut after
// their headers: Stop shut down the reads of connections being answered (cpp-httplib 0.11.4's
// SocketStream::is_writable peeks the end of the stream) and closed the listening socket while
// content providers were still to write (cpp-httplib writes no provider body after that).
TEST(StopTest, StopUnderASaturatedPoolAnswersEveryRequestItHandledAndKeepsEveryWrite) {
  for (int round = 0; round < 5; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    StopRound r;
    RunStopRound(&r);
    ASSERT_FALSE(HasFatalFailure());
    RecordProperty("round" + std::to_string(round), Describe(r));
    EXPECT_LT(r.stop_took.count(), 2000);
    EXPECT_LT(r.clients_took.count(), 3000);  // no client waited out its 5 s read
    EXPECT_TRUE(r.clients.problems.empty())
        << r.clients.problems.size() << " bad answers, the first: " << r.clients.problems[0];
    EXPECT_GE(r.clients.acknowledged.size(), 30u);
    // The pool was saturated: answers closed their connections so that waiting ones were served.
    EXPECT_GT(r.clients.closed_after_answer, 0);
    for (const std::string& id : r.clients.acknowledged) EXPECT_EQ(r.stored.count(id), 1u) << id;
    for (const std::string& id : r.stored) EXPECT_EQ(r.clients.sent.count(id), 1u) << id;
    EXPECT_EQ(r.stored.count("cut"), 0u);
    EXPECT_TRUE(r.clients.cut.empty())
        << r.clients.cut.size() << " answers cut short, the first: " << r.clients.cut[0];
    EXPECT_EQ(r.stored.size(), r.clients.acknowledged.size());  // every committed write answered
  }
}

// A request refused before its body is read (here: a wrong Host) must end its connection also
// while the server stops: else its unread body is parsed as the next request and run past the
// Host and token checks (request smuggling). The review of session 11 found that skipping
// every close once Stop began did exactly that (the body's POST was answered 201 and stored)
// while Stop waited for a closing answer. Since session 12 Stop waits for no answer, and a
// refusal that comes during it either gets its 403 with "Connection: close" or finds its
// connection's reads shut down (no answer): either way the body is never run. Set-up: 2
// workers; one blocked writing a 4.9 MB answer to a client that reads nothing (which must not
// hold the stop either); the other serves a keep-alive client that sends the refused request
// right after Stop began.
TEST(StopTest, ARefusalDuringTheStopEndsItsConnectionSoItsBodyIsNeverRun) {
  HttpOptions options;
  options.threads = 2;
  options.keep_alive_timeout_s = 10;
  options.read_timeout_s = 60;
  options.write_timeout_s = 60;
  TestServer server(options);
  const std::string big = testing::BigBehaviorJson();
  {
    auto client = server.Client();
    client.set_read_timeout(60, 0);
    auto stored = client.Post("/v1/casebases/hexapod/behaviors", big, "application/json");
    ASSERT_TRUE(stored && stored->status == 201);
  }
  const std::string host = "Host: 127.0.0.1:" + std::to_string(server.port()) + "\r\n";
  const std::string get_big = "GET /v1/casebases/hexapod/behaviors/big HTTP/1.1\r\n" + host + "\r\n";
  auto slow_reader = std::make_unique<RawConnection>(server.port(), 4096);
  ASSERT_TRUE(slow_reader->Send(get_big.substr(0, get_big.size() - 1)));  // holds worker 1
  RawConnection keep_alive(server.port());  // worker 2
  ASSERT_TRUE(keep_alive.Send("GET /v1/health HTTP/1.1\r\n" + host + "\r\n"));
  bool closed = false;
  const std::string health = keep_alive.ReadAnswer(&closed);
  ASSERT_EQ(health.rfind("HTTP/1.1 200", 0), 0u) << health;
  ASSERT_FALSE(closed);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  RawConnection newcomer(server.port());  // waits for a worker: the big answer closes
  ASSERT_TRUE(newcomer.Send("GET /v1/health HTTP/1.1\r\n" + host + "\r\n"));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(slow_reader->Send(get_big.substr(get_big.size() - 1)));  // never read
  ASSERT_TRUE(slow_reader->ReadableWithin(std::chrono::seconds(10)));    // its answer started
  const auto stop_began = Clock::now();
  std::thread stopper([&] { server.Shutdown(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::string inner_body =
      R"({"name": "smuggled", "type": "parameter", "parameters": {"a": {"b": 1}}})";
  const std::string inner = "POST /v1/casebases/hexapod/behaviors HTTP/1.1\r\n" + host +
                            "Content-Type: application/json\r\nContent-Length: " +
                            std::to_string(inner_body.size()) + "\r\n\r\n" + inner_body;
  ASSERT_TRUE(keep_alive.Send("POST /v1/casebases/hexapod/behaviors HTTP/1.1\r\n"
                              "Host: evil.example\r\nContent-Type: application/json\r\n"
                              "Content-Length: " + std::to_string(inner.size()) + "\r\n\r\n"));
  const std::string refusal = keep_alive.ReadAnswer(&closed, std::chrono::seconds(2));
  if (!refusal.empty()) {  // else the connection's reads were shut down first
    EXPECT_EQ(refusal.rfind("HTTP/1.1 403", 0), 0u) << refusal;
    EXPECT_NE(refusal.find("Connection: close"), std::string::npos) << refusal;
  }
  (void)keep_alive.Send(inner);  // the declared body: it must not be run
  std::string after;
  for (int i = 0; i < 2 && !closed; ++i) after += keep_alive.ReadAnswer(&closed, std::chrono::seconds(2));
  EXPECT_EQ(after.find("HTTP/1.1"), std::string::npos) << "the refused request's body was run:\n"
                                                      << after;
  stopper.join();  // the client that reads nothing does not hold it
  EXPECT_LT(std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - stop_began).count(),
            2000);
  slow_reader.reset();
  auto store = testing::OpenReadOnly(server.db());
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  auto content = (*store)->Read("hexapod");
  ASSERT_TRUE(content.ok()) << content.status().ToString();
  for (const auto& casebase : content->casebases) {
    for (const auto& behavior : casebase.behaviors) EXPECT_NE(behavior.name, "smuggled");
  }
}

}  // namespace
}  // namespace bblib
