// DecodeExperiencesJson's direct reading of plain bodies (protocol/experience_codec_fast.cc)
// against the JSON tree decoder, on random bodies (fixed seed: key orders, aliases, number
// notations, -0, {"value": x} and {"mean", "std"} forms, whitespace, batches) and on mutants of
// them (bytes deleted, inserted, replaced, truncations, repeated and unknown keys, numbers out
// of range or outside JSON's grammar, escapes and non-ASCII strings). Whenever the direct
// reading takes a body, the tree decoder accepts it with bit-for-bit the same experiences; and
// DecodeExperiencesJson answers every body exactly as the tree decoder does (value or error:
// code, message, details). Every plain valid body is taken by the direct reading.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "protocol/json_codec.h"

namespace bblib {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void ExpectSameBatch(const ExperienceBatch& a, const ExperienceBatch& b, const std::string& body) {
  ASSERT_EQ(a.batch, b.batch) << body;
  ASSERT_EQ(a.items.size(), b.items.size()) << body;
  for (std::size_t k = 0; k < a.items.size(); ++k) {
    const Experience& x = a.items[k].experience;
    const Experience& y = b.items[k].experience;
    EXPECT_EQ(a.items[k].inline_configuration.has_value(),
              b.items[k].inline_configuration.has_value()) << body;
    EXPECT_EQ(x.experience_id, y.experience_id) << body;
    EXPECT_EQ(x.configuration, y.configuration) << body;
    EXPECT_EQ(x.setup, y.setup) << body;
    EXPECT_EQ(x.source, y.source) << body;
    EXPECT_EQ(x.origin, y.origin) << body;
    EXPECT_EQ(x.committed_at_ms, y.committed_at_ms) << body;
    EXPECT_EQ(x.outcome, y.outcome) << body;
    ASSERT_EQ(x.state.size(), y.state.size()) << body;
    for (std::size_t i = 0; i < x.state.size(); ++i) {
      EXPECT_TRUE(SameBits(x.state[i], y.state[i])) << body << " state " << i;
    }
    ASSERT_EQ(x.performance.size(), y.performance.size()) << body;
    for (std::size_t i = 0; i < x.performance.size(); ++i) {
      EXPECT_TRUE(SameBits(x.performance[i].mean, y.performance[i].mean)) << body << " perf " << i;
      EXPECT_TRUE(SameBits(x.performance[i].std, y.performance[i].std)) << body << " std " << i;
    }
  }
}

// Checks one body; returns whether the direct reading took it.
bool Check(const std::string& body, const Schema& schema) {
  std::optional<ExperienceBatch> fast = DecodeExperiencesFast(body, schema);
  Result<ExperienceBatch> tree = DecodeExperiencesJsonTree(body, schema);
  Result<ExperienceBatch> both = DecodeExperiencesJson(body, schema);
  if (fast) {
    EXPECT_TRUE(tree.ok()) << body << "\n" << tree.status().ToString();
    if (tree.ok()) ExpectSameBatch(*fast, *tree, body);
  }
  EXPECT_EQ(both.ok(), tree.ok()) << body;
  if (both.ok() && tree.ok()) {
    ExpectSameBatch(*both, *tree, body);
  } else if (!both.ok() && !tree.ok()) {
    EXPECT_EQ(both.status().code(), tree.status().code()) << body;
    EXPECT_EQ(both.status().message(), tree.status().message()) << body;
    EXPECT_EQ(both.status().details(), tree.status().details()) << body;
  }
  return fast.has_value();
}

class BodyMaker {
 public:
  explicit BodyMaker(std::uint64_t seed) : random_(seed) {}

  // A valid experience object; `plain` false when it holds something only the tree decoder
  // reads (an integer of 19 digits).
  std::string Experience(int id, bool* plain) {
    std::vector<std::string> members = {
        Member("experience_id", "\"e-" + std::to_string(id) + "\""),
        Member("configuration", "\"walk\""), Member("setup", "\"sim\""),
        Member("state", State(plain)), Member("performance", Performance(plain))};
    if (Pick(2)) members.push_back(Member("source", Pick(2) ? "\"farm-1\"" : "\"\""));
    if (Pick(2)) members.push_back(Member("outcome", Pick(2) ? "\"ok\"" : "\"failure\""));
    std::shuffle(members.begin(), members.end(), random_);
    return Object(members);
  }

  std::string Body(int id, bool* plain) {
    *plain = true;
    if (Pick(5) != 0) return Space() + Experience(id, plain) + Space();
    std::string list = "[";
    int n = 1 + Pick(3);
    for (int k = 0; k < n; ++k) list += (k ? "," : "") + Space() + Experience(id * 10 + k, plain);
    return Object({Member("experiences", list + Space() + "]")});
  }

  int Pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(random_); }

 private:
  std::string Space() {
    static const char* kSpaces[] = {"", "", " ", "\n  ", "\t", "\r\n"};
    return kSpaces[Pick(6)];
  }
  std::string Member(const std::string& key, const std::string& value) {
    return Space() + "\"" + key + "\"" + Space() + ":" + Space() + value;
  }
  std::string Object(const std::vector<std::string>& members) {
    std::string out = "{";
    for (std::size_t i = 0; i < members.size(); ++i) out += (i ? "," : "") + members[i];
    return out + Space() + "}";
  }
  // A number around `center`, in one of JSON's notations.
  std::string Number(double center, bool* plain) {
    switch (Pick(9)) {
      case 0: return std::to_string(static_cast<long long>(center));  // an integer
      case 1: return "-0";
      case 2: return "0";
      case 3: return "-0.0";
      case 4: {
        if (Pick(8) != 0) return "12345678901234567";
        *plain = false;  // 19 digits: read by the tree decoder only
        return "1234567890123456789";
      }
      case 5: return std::to_string(center / 7.0) + "e" + std::to_string(Pick(5) - 2);
      case 6: return std::to_string(center) + "E+1";
      default: {
        char text[32];
        std::snprintf(text, sizeof text, "%.17g",
                      center * std::uniform_real_distribution<double>(0.5, 1.5)(random_));
        return text;
      }
    }
  }
  std::string State(bool* plain) {
    // Canonical names or aliases (Schema::FindState normalizes spaces and case).
    const std::vector<std::vector<std::string>> names = {
        {"step_hazard", "Step Hazard"}, {"slope_x", "slope x"}, {"slope_y", "SLOPE_Y"},
        {"roughness", "roughness"}};
    const double centers[] = {0.04, 3.0, -1.0, 0.12};
    std::vector<std::string> members;
    for (std::size_t i = 0; i < names.size(); ++i) {
      std::string value = Number(centers[i], plain);
      if (Pick(3) == 0) value = "{" + Member("value", value) + Space() + "}";
      members.push_back(Member(names[i][static_cast<std::size_t>(Pick(2))], value));
    }
    std::shuffle(members.begin(), members.end(), random_);
    return Object(members);
  }
  std::string Performance(bool* plain) {
    const std::vector<std::pair<std::string, double>> features = {
        {"velocity_x", 45.2}, {"velocity_y", 5}, {"turn_rate", 0.5}, {"body_height", 250},
        {"body_width", 890}, {"ssm", 145}, {"dsa", 20}, {"epd", 0.73},
        {Pick(2) ? "power" : "Power Consumption", 119}, {"body_vibration", 4}};
    std::vector<std::string> members;
    for (const auto& [name, center] : features) {
      std::string value;
      switch (Pick(4)) {
        case 0: value = Number(center, plain); break;
        case 1: value = "{" + Member("mean", Number(center, plain)) + "}"; break;
        case 2:
          value = "{" + Member("mean", Number(center, plain)) + "," +
                  Member("std", Number(1.0, plain)) + "}";
          break;
        default:
          value = "{" + Member("std", Number(2.0, plain)) + "," +
                  Member("mean", Number(center, plain)) + "}";
      }
      members.push_back(Member(name, value));
    }
    std::shuffle(members.begin(), members.end(), random_);
    return Object(members);
  }

  std::mt19937_64 random_;
};

// Mutants of a body: what a broken client or a fuzzer sends.
std::vector<std::string> Mutants(const std::string& body, BodyMaker& maker) {
  static const std::vector<std::string> kInserts = {
      "{", "}", "[", "]", ",", ":", "\"", "\\", " ", "0", "-", "e", ".", "x", "null", "true",
      "\"setup\": \"sim\",", "\"extra\": 1,", "\\u0041", "\xc3\xa9", "1e400", "01", "\x01"};
  std::vector<std::string> out;
  auto at = [&] { return static_cast<std::size_t>(maker.Pick(static_cast<int>(body.size()))); };
  for (int k = 0; k < 12; ++k) {
    std::string m = body;
    switch (k % 4) {
      case 0: m.erase(at(), 1); break;
      case 1: m.insert(at(), kInserts[static_cast<std::size_t>(maker.Pick(static_cast<int>(kInserts.size())))]); break;
      case 2: m[at()] = "{}[],:\"0-e.x \\"[maker.Pick(14)]; break;
      default: m.resize(at()); break;
    }
    out.push_back(std::move(m));
  }
  // Repeated and unknown keys right after the first brace, and an escaped or non-ASCII string.
  std::size_t brace = body.find('{');
  for (const char* insert : {"\"setup\": \"sim\", ", "\"gravity\": 9.81, ", "\"experiences\": 1, "}) {
    std::string m = body;
    m.insert(brace + 1, insert);
    out.push_back(std::move(m));
  }
  for (const char* from : {"\"walk\"", "\"sim\"", "0.04"}) {
    std::size_t found = body.find(from);
    if (found == std::string::npos) continue;
    for (const char* to : {"\"w\\u0061lk\"", "\"s\xc3\xadm\"", "1e400", "true", "null", "\"x\""}) {
      std::string m = body;
      m.replace(found, std::strlen(from), to);
      out.push_back(std::move(m));
    }
  }
  out.push_back("\xef\xbb\xbf" + body);  // a UTF-8 byte order mark
  out.push_back(body + " x");
  return out;
}

TEST(ExperienceFastDecodeTest, MatchesTheTreeDecoderOnRandomAndBrokenBodies) {
  Schema schema = ReferenceHexapodSchema();
  BodyMaker maker(20261213);
  int taken = 0, plain_bodies = 0, mutants = 0, mutants_taken = 0;
  for (int id = 0; id < 400; ++id) {
    bool plain = true;
    std::string body = maker.Body(id, &plain);
    ASSERT_TRUE(DecodeExperiencesJsonTree(body, schema).ok())
        << body << "\n" << DecodeExperiencesJsonTree(body, schema).status().ToString();
    bool fast = Check(body, schema);
    if (plain) {
      ++plain_bodies;
      EXPECT_TRUE(fast) << "a plain body went to the tree decoder: " << body;
    }
    taken += fast ? 1 : 0;
    for (const std::string& mutant : Mutants(body, maker)) {
      ++mutants;
      mutants_taken += Check(mutant, schema) ? 1 : 0;
    }
  }
  EXPECT_GT(plain_bodies, 150);
  EXPECT_GE(taken, plain_bodies);
  // Most mutants are broken; the few the direct reading takes (whitespace, a digit changed)
  // were checked against the tree decoder above.
  EXPECT_LT(mutants_taken, mutants / 4);
  std::printf("bodies taken directly: %d of 400 (%d plain); mutants: %d, taken directly %d\n",
              taken, plain_bodies, mutants, mutants_taken);
}

TEST(ExperienceFastDecodeTest, TheIngestBodyAndItsEncodingAreTakenDirectly) {
  Schema schema = ReferenceHexapodSchema();
  const std::string body =
      R"({"experience_id": "op3-000123", "configuration": "planar_rigid_test3", "setup": "sim",
    "source": "out_op3", "outcome": "ok",
    "state": {"step_hazard": 0.04, "slope x": {"value": 3.0}, "slope_y": -1.0, "roughness": 0.12},
    "performance": {"velocity_x": {"mean": 45.2, "std": 3.1}, "velocity_y": 5, "turn_rate": 0,
      "body_height": 250, "body_width": 890, "ssm": 145, "dsa": 20, "epd": {"mean": 0.73},
      "power consumption": 119, "body_vibration": 4}})";
  EXPECT_TRUE(Check(body, schema));
  auto decoded = DecodeExperiencesJson(body, schema);
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_TRUE(Check(EncodeExperienceJson(decoded->items[0].experience, schema), schema));
  EXPECT_TRUE(Check(EncodeExperienceBatchJson({decoded->items[0].experience}, schema), schema));
  // An inline configuration is the tree decoder's.
  std::string inline_body = body;
  inline_body.replace(inline_body.find("\"planar_rigid_test3\""), 20,
                      R"({"name": "c1", "behaviors": {"tripod": 1.0}})");
  EXPECT_FALSE(DecodeExperiencesFast(inline_body, schema).has_value());
  (void)Check(inline_body, schema);
}

}  // namespace
}  // namespace bblib
