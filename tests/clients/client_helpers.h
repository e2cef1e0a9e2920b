// Helpers of the C++ client's tests: a client connected to a TestServer, and the hexapod
// behavior, configuration and experiences the tests post (decoded from the server fixture's
// JSON with the protocol codecs, so that no test hard-codes the schema order).
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "clients/cpp/client.h"
#include "protocol/json_codec.h"
#include "tests/server/server_fixture.h"

namespace bblib::testing {

inline Behavior PatternBehavior() { return DecodeBehaviorJson(kPatternJson).value(); }
inline ConfigurationSpec WalkConfiguration() { return DecodeConfigurationJson(kWalkJson).value(); }

inline std::string ServerUrlOf(const TestServer& server) {
  return "http://127.0.0.1:" + std::to_string(server.port());
}

inline std::unique_ptr<client::Client> Connect(const TestServer& server,
                                               client::ClientOptions options = {}) {
  options.url = ServerUrlOf(server);
  auto created = client::Client::Create(options);
  EXPECT_TRUE(created.ok()) << created.status().ToString();
  return std::move(created).value();
}

// The fixture's experience body, decoded for `schema`.
inline Experience MakeExperience(const Schema& schema, const std::string& id, double velocity_x,
                                 const std::string& configuration = "walk",
                                 const std::string& source = "op1", double slope_x = 3.0) {
  auto batch = DecodeExperiencesJson(ExperienceJson(id, velocity_x, configuration, source, slope_x),
                                     schema);
  EXPECT_TRUE(batch.ok()) << batch.status().ToString();
  return batch->items.at(0).experience;
}

// Stores the pattern behavior and the walk configuration through `client`.
inline void Seed(client::Client& client) {
  auto behavior = client.PutBehavior("hexapod", PatternBehavior());
  ASSERT_TRUE(behavior.ok()) << behavior.status().ToString();
  auto configuration = client.PutConfiguration("hexapod", WalkConfiguration());
  ASSERT_TRUE(configuration.ok()) << configuration.status().ToString();
}

inline std::string Detail(const Status& status, const std::string& key) {
  auto it = status.details().find(key);
  return it == status.details().end() ? "" : it->second;
}

}  // namespace bblib::testing
