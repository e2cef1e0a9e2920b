#include "tests/server/maturity_fixture.h"

#include <gtest/gtest.h>

namespace bblib::testing {

std::string MaturityExperience(const std::string& id, const std::string& configuration,
                               const std::string& setup, const std::string& source, double slope_x,
                               double velocity_x, double turn_rate) {
  return "{\"experience_id\": \"" + id + "\", \"configuration\": \"" + configuration +
         "\", \"setup\": \"" + setup + "\", \"source\": \"" + source +
         "\", \"outcome\": \"ok\", \"state\": {\"step_hazard\": 0, \"slope_x\": " +
         std::to_string(slope_x) +
         ", \"slope_y\": 0, \"roughness\": 0.1}, \"performance\": {\"velocity_x\": " +
         std::to_string(velocity_x) +
         ", \"velocity_y\": 0, \"turn_rate\": " + std::to_string(turn_rate) +
         ", \"body_height\": 250, \"body_width\": 890, \"ssm\": 140, \"dsa\": 20, \"epd\": 0.73, "
         "\"power\": 119, \"body_vibration\": 4}}";
}

void SeedMaturityLibrary(TestServer& server, const std::string& token) {
  auto client = server.Client();
  if (!token.empty()) client.set_bearer_token_auth(token);
  const std::string cb = "/v1/casebases/hexapod";
  auto post = [&](const std::string& path, const std::string& body) {
    auto r = client.Post(cb + path, body, "application/json");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 201) << path << ": " << r->body;
  };
  post("/behaviors", R"({"name": "pattern", "type": "parameter",
      "parameters": {"walking_speed": {"SpeedX": 50}, "posture": {"BodyHeight": 0.25}}})");
  post("/configurations", R"({"name": "walk", "behaviors": {"pattern": 1}})");
  post("/configurations", R"({"name": "turn", "behaviors": {"pattern": 0.5}})");
  post("/experiences", "{\"experiences\": [" +
                           MaturityExperience("e1", "walk", "sim", "op1", 0, 50, 0) + ", " +
                           MaturityExperience("e2", "walk", "sim", "op1", 0, 70, 0) + ", " +
                           MaturityExperience("e3", "walk", "real", "op2", 0, 40, 0) + ", " +
                           MaturityExperience("e4", "turn", "sim", "op2", 5, 0, 5) + "]}");
}

}  // namespace bblib::testing
