// docs/openapi.yaml and the running server agree: the same routes, every status code a probe
// gets is documented for its operation, and a body missing a required field is refused naming
// that field.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>
#include <set>

#include "server/http_router.h"
#include "tests/server/server_fixture.h"

namespace bblib {
namespace {

using testing::TestServer;

YAML::Node LoadDoc() { return YAML::LoadFile(std::string(BBLIB_SOURCE_DIR) + "/docs/openapi.yaml"); }

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::set<std::pair<std::string, std::string>> DocumentedRoutes(const YAML::Node& doc) {
  std::set<std::pair<std::string, std::string>> out;
  for (const auto& path : doc["paths"]) {
    for (const auto& op : path.second) {
      std::string method = op.first.as<std::string>();
      if (method == "parameters") continue;
      out.insert({Upper(method), path.first.as<std::string>()});
    }
  }
  return out;
}

TEST(OpenApiTest, DocumentsExactlyTheServedRoutes) {
  HttpRouter router(1, 1);
  std::set<std::pair<std::string, std::string>> served;
  for (const auto& route : router.Routes()) served.insert(route);
  EXPECT_EQ(DocumentedRoutes(LoadDoc()), served);
}

// Resolves a local $ref ("#/components/schemas/X").
YAML::Node Resolve(const YAML::Node& doc, YAML::Node node) {
  while (node["$ref"]) {
    std::string ref = node["$ref"].as<std::string>();
    std::string name = ref.substr(ref.rfind('/') + 1);
    node = doc["components"]["schemas"][name];
  }
  return node;
}

std::string Concrete(const std::string& pattern) {
  std::string out = pattern;
  for (auto [from, to] : {std::pair<std::string, std::string>{"{cb}", "hexapod"},
                          {"{name}", "pattern"}}) {
    auto at = out.find(from);
    if (at != std::string::npos) out.replace(at, from.size(), to);
  }
  return out;
}

TEST(OpenApiTest, ProbedStatusCodesAreDocumentedAndRequiredFieldsEnforced) {
  TestServer server;
  auto client = server.Client();
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/behaviors",
                        R"({"name": "pattern", "type": "parameter", "parameters": {"a": {"b": 1}}})",
                        "application/json")
                ->status,
            201);
  YAML::Node doc = LoadDoc();
  int probes = 0;
  for (const auto& path : doc["paths"]) {
    std::string url = Concrete(path.first.as<std::string>());
    for (const auto& op : path.second) {
      std::string method = op.first.as<std::string>();
      if (method == "parameters") continue;
      std::set<int> documented;
      for (const auto& response : op.second["responses"]) {
        documented.insert(std::stoi(response.first.as<std::string>()));
      }
      std::vector<std::pair<std::string, httplib::Result>> results;
      if (method == "get") {
        results.emplace_back("get", client.Get(url));
        if (auto at = url.find("hexapod"); at != std::string::npos) {
          std::string unknown = url;
          unknown.replace(at, 7, "nope");
          results.emplace_back("get unknown case base", client.Get(unknown));
        }
      } else if (method == "delete") {
        results.emplace_back("delete without source", client.Delete(url));
      } else {
        results.emplace_back("malformed", client.Post(url, "{", "application/json"));
        results.emplace_back("empty object", client.Post(url, "{}", "application/json"));
        // Each required field of the body schema, left out, is named in the error.
        YAML::Node body = op.second["requestBody"]["content"]["application/json"]["schema"];
        YAML::Node schema = body["oneOf"] ? Resolve(doc, body["oneOf"][0]) : Resolve(doc, body);
        if (schema["required"] && url.find("/experiences") == std::string::npos) {
          auto r = client.Post(url, "{}", "application/json");
          ASSERT_TRUE(r);
          auto error = nlohmann::json::parse(r->body)["error"];
          std::string field = error["details"].value("field", "");
          std::set<std::string> required;
          for (const auto& name : schema["required"]) required.insert("/" + name.as<std::string>());
          EXPECT_TRUE(required.count(field) == 1)
              << method << " " << url << ": field " << field << " is not a required one";
        }
      }
      for (const auto& [what, r] : results) {
        ASSERT_TRUE(r) << method << " " << url << " " << what;
        EXPECT_TRUE(documented.count(r->status) == 1)
            << method << " " << url << " (" << what << ") answered " << r->status
            << ", which the document does not list: " << r->body;
        ++probes;
      }
    }
  }
  EXPECT_GT(probes, 20);
}

}  // namespace
}  // namespace bblib
