// docs/openapi.yaml and the running server agree. Every probe goes over a socket to an
// in-process server on 127.0.0.1 as raw HTTP (so Host, Transfer-Encoding, a missing or oversize
// Content-Length can be sent). For every documented operation:
// - its path answers a method it does not serve with 405 and an Allow header naming exactly the
//   documented methods (so the served methods of each path are the documented ones);
// - a request it should accept is a 2xx, and every answer's body has the documented shape
//   (types and required members of the 2xx schemas and of the error body);
// - with tokens: none is a 401 with WWW-Authenticate: Bearer, another scheme a 401, a wrong
//   token a 403, the read token a 403 on a write; a read-only server refuses each write (403);
//   a foreign Host header is a 403;
// - a request line over cpp-httplib's 8192 bytes is a 414 (which closes the connection: the raw
//   probe reads until it is closed);
// - framing: chunked 411, a POST without Content-Length 411, compressed 415, a POST of another
//   Content-Type 415, a Content-Length over the route's cap 413, a malformed one 400;
// - each POST refuses its documented body without each required member, and with each
//   documented member of another type (nested objects too; experiences included), with
//   400/422 naming that member as details.field;
// - every status answered is listed for the operation, and (the reverse) every listed status
//   was answered by some probe, except the ones Unprobed() names.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "server/http_router.h"
#include "tests/server/server_fixture.h"

namespace bblib {
namespace {

using nlohmann::json;
using testing::ExperienceJson;
using testing::TestServer;

const YAML::Node& Doc() {
  static const YAML::Node doc =
      YAML::LoadFile(std::string(BBLIB_SOURCE_DIR) + "/docs/openapi.yaml");
  return doc;
}

// Follows local references ("#/components/<kind>/<name>").
YAML::Node Resolve(YAML::Node node) {
  if (!node.IsDefined()) return node;
  while (node.IsMap() && node["$ref"]) {
    std::string rest = node["$ref"].as<std::string>().substr(std::string("#/components/").size());
    node = Doc()["components"][rest.substr(0, rest.find('/'))][rest.substr(rest.find('/') + 1)];
  }
  return node;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// A documented operation: method and path pattern ("GET", "/v1/casebases/{cb}").
using Op = std::pair<std::string, std::string>;

std::vector<Op> Operations() {
  std::vector<Op> out;
  for (const auto& path : Doc()["paths"]) {
    for (const auto& op : path.second) {
      if (op.first.as<std::string>() == "parameters") continue;
      out.emplace_back(Upper(op.first.as<std::string>()), path.first.as<std::string>());
    }
  }
  return out;
}

std::set<int> Documented(const Op& op) {
  std::set<int> out;
  for (const auto& r : Doc()["paths"][op.second][Lower(op.first)]["responses"]) {
    out.insert(std::stoi(r.first.as<std::string>()));
  }
  return out;
}

bool IsWrite(const Op& op) {
  return op.first == "DELETE" ||
         (op.first == "POST" && op.second.find("/query") == std::string::npos);
}

// Listed statuses no probe here can produce: 500 (an internal failure) anywhere, and 503 of a
// read (the library's PostgreSQL database unreachable; these servers use SQLite). 503 of a
// write (the server shutting down) is probed.
bool Unprobed(const Op& op, int status) { return status == 500 || (status == 503 && !IsWrite(op)); }

// A URL of the pattern naming the seeded resources (or case base `cb`).
std::string Concrete(const std::string& pattern, const std::string& cb = "hexapod") {
  std::string url = pattern;
  if (auto at = url.find("{cb}"); at != std::string::npos) url.replace(at, 4, cb);
  if (auto at = url.find("{name}"); at != std::string::npos) {
    url.replace(at, 6,
                url.find("/behaviors/") != std::string::npos ? "pattern"
                : url.find("/plots/") != std::string::npos   ? "growth.svg"
                                                             : "walk");
  }
  return url;
}

struct Probe {
  std::string method, url, body;
  // "Name: value"; Host, Content-Type (POST) and Content-Length are added unless given, and
  // "X-No-Length: 1" leaves Content-Length out.
  std::vector<std::string> headers;
};

struct Reply {
  int status = 0;
  std::map<std::string, std::string> headers;  // lower-case names
  std::string body;
};

constexpr const char* kQuad =
    R"({"name": "quad", "state_features": [{"name": "slope", "unit": "deg", "min": -20,
        "max": 20, "step": 5}], "performance_features": [{"name": "speed", "unit": "mm/s",
        "min": 0, "max": 200, "kind": "action"}]})";
constexpr const char* kQuery =
    R"({"state": {"step_hazard": 0.04, "slope_x": 3, "slope_y": -1, "roughness": 0.12},
        "task": {"velocity_x": {"value": 40, "weight": 1}}})";

class OpenApiTest : public ::testing::Test {
 protected:
  Reply Send(const TestServer& server, const Probe& p);
  // Sends; expects a status of `expected`, listed for the operation, with a documented body.
  Reply Check(const TestServer& server, const Probe& p, const std::set<int>& expected);
  static void Validate(YAML::Node schema, const json& value, const std::string& at,
                       std::vector<std::string>* problems);
  void RemoveEach(const TestServer& server, const std::string& url, YAML::Node schema,
                  const json& body, const json& whole, const std::string& at, int* probes);

  void MistypeEach(const TestServer& server, const std::string& url, YAML::Node schema,
                   const json& body, const json& whole, const std::string& at, int* probes);
  void ProbeWhatRoutesAreAbout(TestServer& server);
  void ProbeEveryOperation(TestServer& server);
  void ProbeWrongMethods(TestServer& server);
  void ProbeStoppedWriter(TestServer& server);
  void ProbeTokens(const TestServer& server);
  void ProbeReadOnly(const TestServer& server);

  std::map<Op, std::set<int>> observed_;
  std::map<std::string, std::string> valid_;  // a POST body each POST pattern accepts
  int probes_ = 0;
};

Reply OpenApiTest::Send(const TestServer& server, const Probe& p) {
  std::string request = p.method + " " + p.url + " HTTP/1.1\r\nConnection: close\r\n";
  bool host = false, type = false, length = false;
  for (const auto& h : p.headers) {
    std::string name = Lower(h.substr(0, h.find(':')));
    host |= name == "host";
    type |= name == "content-type";
    length |= name == "content-length" || name == "transfer-encoding" || name == "x-no-length";
    if (name != "x-no-length") request += h + "\r\n";
  }
  if (!host) request += "Host: 127.0.0.1:" + std::to_string(server.port()) + "\r\n";
  if (!type && p.method == "POST") request += "Content-Type: application/json\r\n";
  if (!length && (p.method == "POST" || !p.body.empty())) {
    request += "Content-Length: " + std::to_string(p.body.size()) + "\r\n";
  }
  ++probes_;
  std::string raw = server.Raw(request + "\r\n" + p.body);
  Reply reply;
  std::size_t end = raw.find("\r\n\r\n");
  if (raw.rfind("HTTP/1.1 ", 0) != 0 || end == std::string::npos) return reply;
  reply.status = std::stoi(raw.substr(9, 3));
  for (std::size_t at = raw.find("\r\n") + 2; at < end;) {
    std::size_t eol = raw.find("\r\n", at);
    std::string line = raw.substr(at, eol - at);
    std::size_t colon = line.find(':');
    std::size_t value = line.find_first_not_of(' ', colon + 1);
    reply.headers[Lower(line.substr(0, colon))] =
        value == std::string::npos ? "" : line.substr(value);
    at = eol + 2;
  }
  reply.body = raw.substr(end + 4);
  return reply;
}

Reply OpenApiTest::Check(const TestServer& server, const Probe& p, const std::set<int>& expected) {
  HttpRouter router(1, 1);
  Op op{p.method == "HEAD" ? "GET" : p.method,
        router.Match(p.method, p.url.substr(0, p.url.find('?'))).pattern};
  Reply r = Send(server, p);
  std::string what = p.method + " " + p.url + (p.headers.empty() ? "" : " [" + p.headers[0] + "]");
  EXPECT_TRUE(expected.count(r.status) == 1) << what << " answered " << r.status << ": " << r.body;
  EXPECT_TRUE(Documented(op).count(r.status) == 1)
      << what << " answered " << r.status << ", not listed for " << op.first << " " << op.second
      << ": " << r.body;
  observed_[op].insert(r.status);
  if (Documented(op).count(r.status) == 0) return r;
  YAML::Node response =
      Resolve(Doc()["paths"][op.second][Lower(op.first)]["responses"][std::to_string(r.status)]);
  if (!response) return r;
  bool listed = false;
  for (const auto& content : response["content"]) {
    std::string media = content.first.as<std::string>();
    if (r.headers["content-type"].rfind(media, 0) != 0) continue;
    listed = true;
    if (media == "application/json" && p.method != "HEAD") {
      std::vector<std::string> problems;
      Validate(content.second["schema"], json::parse(r.body, nullptr, false), "", &problems);
      EXPECT_TRUE(problems.empty()) << what << " (" << r.status << "): " << problems[0];
    }
  }
  EXPECT_TRUE(listed) << what << " answered " << r.status << " as " << r.headers["content-type"];
  return r;
}

// Checks `value` against the schema: types, nullable, oneOf, required members, properties,
// additionalProperties and (the first 20) items.
void OpenApiTest::Validate(YAML::Node schema, const json& value, const std::string& at,
                           std::vector<std::string>* problems) {
  schema = Resolve(schema);
  if (!schema.IsMap()) return;
  if (value.is_null() && schema["nullable"] && schema["nullable"].as<bool>()) return;
  if (schema["oneOf"]) {
    for (const auto& alternative : schema["oneOf"]) {
      std::vector<std::string> mine;
      Validate(alternative, value, at, &mine);
      if (mine.empty()) return;
    }
    problems->push_back(at + " matches no alternative");
    return;
  }
  std::string type = schema["type"] ? schema["type"].as<std::string>() : "";
  if (!(type.empty() || (type == "object" && value.is_object()) ||
        (type == "array" && value.is_array()) || (type == "string" && value.is_string()) ||
        (type == "integer" && value.is_number_integer()) ||
        (type == "number" && value.is_number()) || (type == "boolean" && value.is_boolean()))) {
    problems->push_back(at + " is not of type " + type + ": " + value.dump().substr(0, 80));
    return;
  }
  if (value.is_object()) {
    for (const auto& name : schema["required"]) {
      if (!value.contains(name.as<std::string>())) {
        problems->push_back(at + "/" + name.as<std::string>() + " is missing");
      }
    }
    for (const auto& [key, member] : value.items()) {
      YAML::Node sub = schema["properties"][key];
      if (!sub) sub = schema["additionalProperties"];
      if (sub && sub.IsMap()) Validate(sub, member, at + "/" + key, problems);
    }
  }
  if (value.is_array() && schema["items"]) {
    for (std::size_t i = 0; i < value.size() && i < 20; ++i) {
      Validate(schema["items"], value[i], at + "/" + std::to_string(i), problems);
    }
  }
}

// Leaves out each required member of `body` (at `at` in `whole`) and of its nested objects in
// turn: each is a 400/422 naming the member.
void OpenApiTest::RemoveEach(const TestServer& server, const std::string& url, YAML::Node schema,
                             const json& body, const json& whole, const std::string& at,
                             int* probes) {
  schema = Resolve(schema);
  if (schema["oneOf"]) schema = Resolve(schema["oneOf"][0]);
  for (const auto& required : schema["required"]) {
    std::string name = required.as<std::string>();
    ASSERT_TRUE(body.contains(name)) << url << ": the valid body has no " << at << "/" << name;
    json without = whole;
    without[json::json_pointer(at)].erase(name);
    Reply r = Check(server, {"POST", url, without.dump(), {}}, {400, 422});
    auto error = json::parse(r.body, nullptr, false);
    EXPECT_EQ(error.is_object() ? error.value(json::json_pointer("/error/details/field"), "") : "",
              at + "/" + name)
        << "POST " << url << " without " << at << "/" << name << ": " << r.body;
    ++*probes;
  }
  for (const auto& [key, member] : body.items()) {
    YAML::Node sub = Resolve(schema["properties"][key]);
    if (member.is_object() && sub.IsMap() && sub["required"]) {
      RemoveEach(server, url, sub, member, whole, at + "/" + key, probes);
    }
  }
}

// Gives each documented member of `body` (at `at` in `whole`), and of its nested objects, a
// value of another type in turn: each is a 400/422 naming the member.
void OpenApiTest::MistypeEach(const TestServer& server, const std::string& url, YAML::Node schema,
                              const json& body, const json& whole, const std::string& at,
                              int* probes) {
  schema = Resolve(schema);
  if (schema["oneOf"]) schema = Resolve(schema["oneOf"][0]);
  for (const auto& [key, member] : body.items()) {
    YAML::Node sub = Resolve(schema["properties"][key]);
    if (!sub.IsMap() || !sub["type"]) continue;  // oneOf members take several types
    std::string type = sub["type"].as<std::string>();
    json wrong = type == "string" ? json(12) : json("x");
    json mistyped = whole;
    mistyped[json::json_pointer(at + "/" + key)] = wrong;
    Reply r = Check(server, {"POST", url, mistyped.dump(), {}}, {400, 422});
    auto error = json::parse(r.body, nullptr, false);
    EXPECT_EQ(error.is_object() ? error.value(json::json_pointer("/error/details/field"), "") : "",
              at + "/" + key)
        << "POST " << url << " with " << at << "/" << key << " = " << wrong << ": " << r.body;
    ++*probes;
    if (member.is_object() && sub["properties"]) {
      MistypeEach(server, url, sub, member, whole, at + "/" + key, probes);
    }
  }
}

// What each route is about: created, known, conflicting, unprocessable, unknown in the path.
void OpenApiTest::ProbeWhatRoutesAreAbout(TestServer& server) {
  const std::string cb = "/v1/casebases/hexapod";
  auto check = [&](const std::string& method, const std::string& url, const std::string& body,
                   std::set<int> expected, std::vector<std::string> headers = {}) {
    return Check(server, {method, url, body, std::move(headers)}, expected);
  };
  check("POST", cb + "/behaviors", testing::kPatternJson, {201});
  check("POST", cb + "/behaviors", testing::kPatternJson, {200});
  check("POST", cb + "/behaviors", R"({"name": "pattern", "type": "parameter",
                                       "parameters": {"a": 1}})",
        {409});
  check("POST", cb + "/behaviors", R"({"name": "g", "type": "spline"})", {422});
  check("POST", cb + "/configurations", testing::kWalkJson, {201});
  check("POST", cb + "/configurations", testing::kWalkJson, {200});
  check("POST", cb + "/configurations", R"({"name": "walk", "behaviors": {"pattern": 0.5}})",
        {409});
  check("POST", cb + "/configurations", R"({"name": "run", "behaviors": {"unknown": 1}})", {422});
  check("POST", cb + "/experiences", ExperienceJson("e1", 40), {201});
  check("POST", cb + "/experiences", ExperienceJson("e1", 40), {200});
  check("POST", cb + "/experiences", ExperienceJson("e1", 41), {409});
  check("POST", cb + "/experiences", "{\"experiences\": [" + ExperienceJson("e2", 42) + "]}",
        {201});
  std::string unknown_feature = ExperienceJson("e3", 40);
  unknown_feature.insert(unknown_feature.find("\"step_hazard\""), "\"wind\": 1, ");
  check("POST", cb + "/experiences", unknown_feature, {422});
  check("POST", "/v1/casebases", kQuad, {201});
  check("POST", "/v1/casebases", kQuad, {409});
  check("POST", "/v1/casebases", R"({"name": "bad", "performance_features": [],
        "state_features": [{"name": "s", "min": 1, "max": 0, "step": 1}]})",
        {422});
  const std::string gust =
      R"({"state_feature": {"name": "gust", "unit": "m/s", "min": 0, "max": 10, "step": 1}})";
  check("POST", "/v1/casebases/quad/features", gust, {201});
  check("POST", "/v1/casebases/quad/features", gust, {422});  // the name is taken
  check("POST", cb + "/query", kQuery, {200});
  check("POST", cb + "/query", R"({"state": {"wind": 1}})", {422});
  check("GET", cb + "/evaluations?offset=-1", "", {400});
  check("GET", cb + "/stats?min_n=0", "", {400});
  check("GET", cb + "/plots/growth.svg?min_n=0", "", {400});
  check("GET", cb + "/plots/coverage.svg?x=wind", "", {422});
  check("GET", cb + "/plots/nothing.svg", "", {404});
  check("GET", cb + "/export?format=xml", "", {400});
  check("GET", cb + "/behaviors/none", "", {404});
  check("GET", cb + "/configurations/none", "", {404});
  check("DELETE", cb + "/experiences", "", {400});  // no source
  std::string exported = check("GET", cb + "/export", "", {200}).body;
  std::string yaml = check("GET", cb + "/export?format=yaml", "", {200}).body;
  check("POST", cb + "/import", exported, {200});
  check("POST", cb + "/import", yaml, {200}, {"Content-Type: application/yaml"});
  check("POST", cb + "/import", R"({"format": "other", "version": 1})", {422});
  json changed = json::parse(exported);
  ASSERT_FALSE(changed["casebases"][0]["experiences"].empty()) << exported.substr(0, 400);
  changed["casebases"][0]["experiences"][0]["setup"] = "real";  // a known id, other content
  check("POST", cb + "/import", changed.dump(), {409});
  // A document without case bases reaches the case base check.
  std::string empty = R"({"format": )" + changed["format"].dump() + R"(, "version": 1})";
  check("POST", "/v1/casebases/nope/import", empty, {404});
  valid_ = {
      {"/v1/casebases", R"({"name": "quad2", "state_features": [{"name": "s", "min": 0,
           "max": 1, "step": 0.5}], "performance_features": [{"name": "p", "min": 0, "max": 1,
           "kind": "action"}]})"},
      {"/v1/casebases/{cb}/features",
       R"({"state_feature": {"name": "wind", "unit": "m/s", "min": 0, "max": 9, "step": 3}})"},
      {"/v1/casebases/{cb}/behaviors",
       R"({"name": "b2", "type": "parameter", "parameters": {"walking_speed": {"SpeedX": 20}}})"},
      {"/v1/casebases/{cb}/configurations", R"({"name": "c2", "behaviors": {"pattern": 1}})"},
      {"/v1/casebases/{cb}/experiences", ExperienceJson("e4", 40)},
      {"/v1/casebases/{cb}/query", kQuery},
      {"/v1/casebases/{cb}/import", exported}};
}

// Each operation: accepted, HEAD as GET, an unknown case base, bodies, framing, Host.
void OpenApiTest::ProbeEveryOperation(TestServer& server) {
  for (const auto& [method, pattern] : Operations()) {
    const bool post = method == "POST";
    const bool import = pattern.find("/import") != std::string::npos;
    // Features are added to quad (a grown hexapod would refuse the seeded experiences).
    const std::string cb = pattern.find("/features") != std::string::npos ? "quad" : "hexapod";
    const std::string query = method == "DELETE" ? "?source=op9" : "";
    const std::string url = Concrete(pattern, cb) + query;
    const std::string body = post ? valid_[pattern] : "";
    ASSERT_TRUE(!post || !body.empty()) << "no valid body for POST " << pattern;
    Reply ok = Check(server, {method, url, body, {}}, {200, 201});
    if (method == "GET") Check(server, {"HEAD", url, "", {}}, {ok.status});
    if (pattern.find("{cb}") != std::string::npos) {
      // The import of a document naming hexapod to another case base is a 422.
      Check(server, {method, Concrete(pattern, "nope") + query, body, {}}, {import ? 422 : 404});
    }
    if (post) {
      Check(server, {method, url, "{", {}}, {400});
      Check(server, {method, url, "{}", {"Content-Type: text/plain"}}, {415});
      Check(server, {method, url, "", {"X-No-Length: 1"}}, {411});
      int removals = 0;
      json whole = json::parse(body);
      RemoveEach(
          server, url,
          Doc()["paths"][pattern]["post"]["requestBody"]["content"]["application/json"]["schema"],
          whole, whole, "", &removals);
      EXPECT_EQ(removals > 0, pattern.find("/query") == std::string::npos) << pattern;
      int mistyped = 0;
      MistypeEach(
          server, url,
          Doc()["paths"][pattern]["post"]["requestBody"]["content"]["application/json"]["schema"],
          whole, whole, "", &mistyped);
      EXPECT_GT(mistyped, 0) << pattern;
    }
    const std::size_t cap = import ? std::size_t{256} << 20 : std::size_t{8} << 20;
    Check(server, {method, url, "", {"Content-Length: " + std::to_string(cap + 1)}}, {413});
    Check(server, {method, url, "", {"Content-Length: 12abc"}}, {400});
    Check(
        server,
        {method, url + (query.empty() ? "?" : "&") + "pad=" + std::string(9000, 'a'), "", {}},
        {414});
    Check(server, {method, url, "0\r\n\r\n", {"Transfer-Encoding: chunked"}}, {411});
    Check(server, {method, url, "{}", {"Content-Encoding: gzip"}}, {415});
    Check(server, {method, url, body, {"Range: x"}}, {416});  // cpp-httplib's, before routing
    if (!post && method != "DELETE") Check(server, {method, url, "{}", {}}, {400});  // a body
    Reply host = Check(
        server, {method, url, body, {"Host: rebind.example:" + std::to_string(server.port())}},
        {403});
    EXPECT_NE(host.body.find("forbidden_host"), std::string::npos) << host.body;
  }
}

// Each path: a method it does not serve is a 405 whose Allow header is the documented set.
void OpenApiTest::ProbeWrongMethods(TestServer& server) {
  std::map<std::string, std::set<std::string>> methods;  // pattern -> documented methods
  for (const auto& [method, pattern] : Operations()) methods[pattern].insert(method);
  for (const auto& [pattern, served] : methods) {
    std::string allow;
    for (const auto& m : served) allow += (allow.empty() ? "" : ", ") + m;  // byte order
    Reply r = Send(server, {"PUT", Concrete(pattern), "{}", {}});
    EXPECT_EQ(r.status, 405) << pattern;
    EXPECT_EQ(r.headers["allow"], allow) << pattern;
    for (const auto& m : served) {
      EXPECT_TRUE(Documented({m, pattern}).count(405) == 1) << m << " " << pattern;
      if (r.status == 405) observed_[{m, pattern}].insert(405);
    }
  }
  EXPECT_EQ(Send(server, {"GET", "/v1/nowhere", "", {}}).status, 404);
  Check(server, {"DELETE", "/v1/casebases/hexapod/experiences?source=op1", "", {}}, {200});
}

// Writes once the service has stopped (as during a shutdown): 503.
void OpenApiTest::ProbeStoppedWriter(TestServer& server) {
  server.service().Stop();
  for (const auto& op : Operations()) {
    if (!IsWrite(op)) continue;
    std::string url =
        Concrete(op.second, op.second.find("/features") != std::string::npos ? "quad" : "hexapod");
    Check(server,
          {op.first,
           url + (op.first == "DELETE" ? "?source=op2" : ""),
           op.first == "POST" ? valid_[op.second] : "",
           {}},
          {503});
  }
}

// Tokens: none 401 (WWW-Authenticate: Bearer), another scheme 401, a wrong one 403, the read
// token on a write 403; the write token also grants reads. The dashboard needs none.
void OpenApiTest::ProbeTokens(const TestServer& server) {
  for (const auto& op : Operations()) {
    const auto& [method, pattern] = op;
    Probe p{method,
            Concrete(pattern) + (method == "DELETE" ? "?source=op9" : ""),
            method == "POST" ? valid_[pattern] : "",
            {}};
    if (Doc()["paths"][pattern][Lower(method)]["security"].IsDefined()) {
      Check(server, p, {200});
      continue;
    }
    Reply none = Check(server, p, {401});
    EXPECT_EQ(none.headers["www-authenticate"], "Bearer") << method << " " << pattern;
    EXPECT_NE(none.body.find("\"unauthorized\""), std::string::npos) << none.body;
    auto with = [&](const std::string& authorization) {
      Probe q = p;
      q.headers = {"Authorization: " + authorization};
      return q;
    };
    Check(server, with("Basic d3JpdGUtc2VjcmV0"), {401});
    Reply wrong = Check(server, with("Bearer wrong"), {403});
    EXPECT_NE(wrong.body.find("\"forbidden\""), std::string::npos) << wrong.body;
    if (IsWrite(op)) {
      Check(server, with("Bearer read-secret"), {403});
    } else {
      Check(server, with("Bearer read-secret"), {200, 404});  // nothing seeded: 404 by name
      Check(server, with("Bearer write-secret"), {200, 404});
    }
  }
}

// A read-only server refuses every write with 403 before reading the body.
void OpenApiTest::ProbeReadOnly(const TestServer& server) {
  for (const auto& op : Operations()) {
    if (!IsWrite(op)) continue;
    Reply r = Check(
        server, {op.first, Concrete(op.second), op.first == "POST" ? valid_[op.second] : "", {}},
        {403});
    EXPECT_NE(r.body.find("read_only"), std::string::npos) << r.body;
  }
}

TEST_F(OpenApiTest, TheServerAnswersAsDocumented) {
  {
    TestServer server;
    ProbeWhatRoutesAreAbout(server);
    ProbeEveryOperation(server);
    ProbeWrongMethods(server);
    ProbeStoppedWriter(server);
  }
  testing::TempDir dir;
  const std::string db = dir.File("secured.db");
  {
    HttpOptions tokens;
    tokens.token = "write-secret";
    tokens.read_token = "read-secret";
    TestServer secured(tokens, {}, db);
    ProbeTokens(secured);
  }
  ServiceOptions read_only;
  read_only.read_only = true;
  ProbeReadOnly(TestServer({}, read_only, db));

  RecordProperty("probes", probes_);
  std::printf("%d probes\n", probes_);
  // The reverse: every listed status was answered by some probe.
  for (const auto& op : Operations()) {
    for (int status : Documented(op)) {
      EXPECT_TRUE(observed_[op].count(status) == 1 || Unprobed(op, status))
          << op.first << " " << op.second << " lists " << status << ", which no probe got";
    }
  }
}

// The probes cannot find a served path the document leaves out: the router's table can.
TEST_F(OpenApiTest, DocumentsEveryRouteOfTheRouter) {
  std::vector<Op> served;
  for (const auto& route : HttpRouter(1, 1).Routes()) served.push_back(route);
  std::vector<Op> documented = Operations();
  std::sort(served.begin(), served.end());
  std::sort(documented.begin(), documented.end());
  EXPECT_EQ(documented, served);
}

}  // namespace
}  // namespace bblib
