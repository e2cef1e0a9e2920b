// DecodeQuery's one-pass scanner against the tree decoder (protocol/query_json_scan.h): on
// generated queries (valid and invalid members, aliases, nulls, number forms, whitespace,
// duplicates, escapes) and on byte mutations of the SPEC query, whatever the scanner accepts
// the tree decoder accepts with a bit-identical QueryRequest, and DecodeQuery's answer (request
// or error body) is the tree decoder's.
#include "protocol/query_json_scan.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdlib>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "protocol/query_json.h"

namespace bblib {
namespace {

// The reference schema with an alias on a state feature (aliases of both kinds get exercised).
Schema TestSchema() {
  Schema schema = ReferenceHexapodSchema();
  schema.state[0].aliases.push_back("hazard");
  schema.state[0].aliases.push_back("Step  Risk");  // an alias stored unnormalized
  return schema;
}

std::uint64_t Bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// Empty when equal, else what differs.
std::string Difference(const QueryRequest& a, const QueryRequest& b) {
  if (a.state.size() != b.state.size()) return "state size";
  for (std::size_t i = 0; i < a.state.size(); ++i) {
    if (a.state[i].feature != b.state[i].feature || Bits(a.state[i].value) != Bits(b.state[i].value) ||
        Bits(a.state[i].weight) != Bits(b.state[i].weight)) {
      return "state term " + std::to_string(i);
    }
  }
  if (a.task.size() != b.task.size()) return "task size";
  for (std::size_t i = 0; i < a.task.size(); ++i) {
    const TaskTerm& x = a.task[i];
    const TaskTerm& y = b.task[i];
    if (x.feature != y.feature || x.value.has_value() != y.value.has_value() ||
        (x.value && Bits(*x.value) != Bits(*y.value)) || Bits(x.weight) != Bits(y.weight)) {
      return "task term " + std::to_string(i);
    }
  }
  if (a.setups != b.setups) return "setups";
  if (a.prefer_real != b.prefer_real || a.criticize != b.criticize) return "booleans";
  if (a.k != b.k || a.seed != b.seed) return "k or seed";
  if (Bits(a.min_relative_similarity) != Bits(b.min_relative_similarity) ||
      Bits(a.max_failure_rate) != Bits(b.max_failure_rate)) {
    return "fractions";
  }
  if (a.missing != b.missing || a.ballpark != b.ballpark) return "missing or ballpark";
  return "";
}

struct Tally {
  int inputs = 0;
  int tree_accepted = 0;
  int scan_accepted = 0;
};

// The differential check of one input.
void Check(const std::string& body, const Schema& schema, Tally* tally) {
  ++tally->inputs;
  Result<QueryRequest> tree = protocol::DecodeQueryTree(body, schema);
  std::optional<QueryRequest> scan = protocol::ScanQuery(body, schema);
  Result<QueryRequest> decoded = DecodeQuery(body, schema);
  if (tree.ok()) ++tally->tree_accepted;
  if (std::getenv("SCAN_DEBUG") && tree.ok() && !protocol::ScanQuery(body, schema)) {
    std::string shown = body;
    for (char& c : shown) if (c == 0 || c == '\n' || c == '\r') c = '@';
    std::printf("tree only: %s\n", shown.c_str());
  }
  if (scan) {
    ++tally->scan_accepted;
    ASSERT_TRUE(tree.ok()) << "scanner accepted what the tree refuses: " << body << "\n"
                           << tree.status().ToString();
    EXPECT_EQ(Difference(*scan, *tree), "") << body;
  }
  ASSERT_EQ(decoded.ok(), tree.ok()) << body;
  if (tree.ok()) {
    EXPECT_EQ(Difference(*decoded, *tree), "") << body;
  } else {
    EXPECT_EQ(decoded.status().code(), tree.status().code()) << body;
    EXPECT_EQ(decoded.status().message(), tree.status().message()) << body;
    EXPECT_EQ(decoded.status().details(), tree.status().details()) << body;
  }
}

// Random query bodies: members drawn from pools of good and bad values, in random order and
// spacing, sometimes repeated, unknown or null.
class QueryGenerator {
 public:
  explicit QueryGenerator(std::uint32_t seed) : rng_(seed) {}

  std::string Body() {
    std::vector<std::string> members;
    const int count = Int(0, 7);
    for (int i = 0; i < count; ++i) members.push_back(Member());
    std::string out = Pick({"", "", "", " ", "\n", "\xEF\xBB\xBF"}) + "{";
    for (std::size_t i = 0; i < members.size(); ++i) {
      if (i > 0) out += Pick({",", ", ", " ,\t", ",\r\n"});
      out += members[i];
    }
    out += Space() + "}" + Pick({"", "", "", "", " ", "\n", " x", ",", "}", std::string(1, '\0')});
    return out;
  }

 private:
  int Int(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool Chance(int percent) { return Int(0, 99) < percent; }
  std::string Pick(std::initializer_list<std::string> options) {
    std::vector<std::string> v(options);
    return v[static_cast<std::size_t>(Int(0, static_cast<int>(v.size()) - 1))];
  }
  std::string Space() { return Pick({"", "", " ", "  ", "\t", "\n "}); }
  std::string Quote(const std::string& s) { return "\"" + s + "\""; }

  std::string Number() {
    switch (Int(0, 14)) {
      case 0: return std::to_string(Int(-300, 300));
      case 1: return "0";
      case 2: return "-0";
      case 3: return "-0.0";
      case 4: return std::to_string(Int(0, 99)) + "." + std::to_string(Int(0, 999));
      case 5: return Pick({"1e2", "1E-3", "2.5e+1", "-1.5e1", "5e-324", "1e-400", "1e400"});
      case 6: return Pick({"18446744073709551615", "18446744073709551616", "9223372036854775807",
                           "-9223372036854775808", "-9223372036854775809",
                           "123456789012345678901234567890"});
      case 7: return Pick({"01", "1.", ".5", "-", "+1", "1e", "0x10", "NaN", "Infinity", "1.5.2"});
      case 8: return std::to_string(Int(1, 12)) + ".0";
      case 9: {
        std::uniform_real_distribution<double> d(-1e3, 1e3);
        char buffer[64];
        std::snprintf(buffer, sizeof(buffer), "%.17g", d(rng_));
        return buffer;
      }
      case 10: return "0.1";
      case 11: return "0." + std::to_string(Int(0, 9)) + std::to_string(Int(0, 9999999));
      case 12: return "1";
      default: return std::to_string(Int(0, 5));
    }
  }

  // A value for a term or an option: usually a number, sometimes something else.
  std::string Scalar() {
    if (Chance(75)) return Number();
    return Pick({"null", "true", "false", "\"x\"", "[]", "{}", "[1]", "nul", "tru"});
  }

  std::string TermObject(bool with_value) {
    std::vector<std::string> parts;
    if (with_value || Chance(30)) parts.push_back(Quote("value") + ":" + Space() + Scalar());
    if (Chance(60)) parts.push_back(Quote("weight") + ":" + Space() + Scalar());
    if (Chance(8)) parts.push_back(Quote(Pick({"value", "weight", "Weight", "w"})) + ": 1");
    if (Chance(50) && parts.size() > 1) std::swap(parts[0], parts[1]);
    std::string out = "{";
    for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? ", " : "") + parts[i];
    return out + "}";
  }

  std::string Terms(bool state) {
    const std::vector<std::string> names =
        state ? std::vector<std::string>{"step_hazard", "slope_x", "slope_y", "roughness",
                                         "Slope X", "hazard", "STEP-HAZARD", "slope_z",
                                         "slope\\u005fy", "r\xC3\xA9", "slope__x", "_slope_y",
                                         "roughness_", "step_risk", "step risk", "Step-Risk"}
              : std::vector<std::string>{"velocity_x", "velocity_y", "turn_rate", "dsa", "epd",
                                         "power", "Power Consumption", "body_height", "ssm",
                                         "speed", "velocity x", "power_consumption",
                                         "power--consumption", "Velocity_X", "dsa\t"};
    std::string out = "{";
    const int count = Int(0, 5);
    for (int i = 0; i < count; ++i) {
      if (i > 0) out += ", ";
      out += Quote(names[static_cast<std::size_t>(Int(0, static_cast<int>(names.size()) - 1))]) +
             ":" + Space();
      out += Chance(55) ? TermObject(state ? !Chance(5) : Chance(70)) : Scalar();
    }
    return out + Space() + "}";
  }

  std::string Member() {
    std::string key;
    std::string value;
    switch (Int(0, 12)) {
      case 0:
      case 1: key = "state"; value = Chance(90) ? Terms(true) : Scalar(); break;
      case 2:
      case 3: key = "task"; value = Chance(90) ? Terms(false) : Scalar(); break;
      case 4: {
        key = "setups";
        if (Chance(10)) { value = Scalar(); break; }
        value = "[";
        const int n = Int(0, 3);
        for (int i = 0; i < n; ++i) {
          value += (i ? ", " : "") +
                   Pick({"\"sim\"", "\"real\"", "\"sim:ode-v1\"", "\":sim\"", "\"a b\"", "\"\"",
                         "1", "null", "\"s\\u0069m\""});
        }
        value += "]";
        break;
      }
      case 5: key = Pick({"prefer_real", "criticize"}); value = Pick({"true", "false", "null", "1", "\"true\""}); break;
      case 6: key = "k"; value = Chance(50) ? std::to_string(Int(-2, 10002)) : Scalar(); break;
      case 7: key = Pick({"min_relative_similarity", "max_failure_rate"}); value = Scalar(); break;
      case 8: key = "missing"; value = Pick({"\"safe\"", "\"curious\"", "\"Safe\"", "null", "3"}); break;
      case 9: key = "ballpark"; value = Pick({"\"best\"", "\"random\"", "\"weighted\"", "\"average\"", "\"mean\"", "null"}); break;
      case 10: key = "seed"; value = Chance(50) ? std::to_string(Int(-5, 1000000)) : Scalar(); break;
      case 11: key = Pick({"limit", "State", "kk", "seed\\u0000"}); value = Scalar(); break;
      default: key = "k"; value = Pick({"5", "5.0", "1e1", "5.5", "10001", "0", "-1", "1e19"}); break;
    }
    return Space() + Quote(key) + Space() + ":" + Space() + value;
  }

  std::mt19937 rng_;
};

constexpr const char* kSpecQuery = R"({"state": {"step_hazard": 0.1, "slope_x": {"value": 5, "weight": 0.5}, "slope_y": 0, "roughness": 0.2},
 "task": {"velocity_x": {"value": 150, "weight": 0.8}, "turn_rate": {"value": 0, "weight": 1},
          "velocity_y": {"value": 0, "weight": 0.2}, "dsa": {"weight": 0.1}, "epd": {"weight": 0.1}},
 "setups": ["sim", "real"], "prefer_real": true, "k": 5, "min_relative_similarity": 0.0,
 "missing": "safe", "criticize": true, "max_failure_rate": 0.2, "ballpark": "best", "seed": 7})";

TEST(QueryScanTest, TheSpecQueryIsScannedAsTheTreeDecodesIt) {
  const Schema schema = TestSchema();
  std::optional<QueryRequest> scan = protocol::ScanQuery(kSpecQuery, schema);
  ASSERT_TRUE(scan.has_value());
  auto tree = protocol::DecodeQueryTree(kSpecQuery, schema);
  ASSERT_TRUE(tree.ok()) << tree.status().ToString();
  EXPECT_EQ(Difference(*scan, *tree), "");
  // The terms in ascending key order, as the tree iterates them.
  ASSERT_EQ(scan->state.size(), 4u);
  EXPECT_EQ(scan->state[0].feature, static_cast<std::size_t>(schema.FindState("roughness")));
  EXPECT_EQ(scan->state[3].feature, static_cast<std::size_t>(schema.FindState("step_hazard")));
}

TEST(QueryScanTest, GivesUpWhereTheTreeDecoderMustAnswer) {
  const Schema schema = TestSchema();
  using namespace std::string_literals;
  for (const std::string& body : {
           R"({"k": 5, "k": 5})"s,                   // duplicate key: malformed JSON
           R"({"state": {"slope_x": 1, "Slope X": 2}})"s,  // one feature twice (422)
           R"({"task": {"velocity_x": {"weight": 1}}})"s,  // an action without a value
           R"({"state": {"slope_x": {"weight": 1}}})"s,    // a state term without a value
           R"({"state": {"slope_x": {"value": null}}})"s,
           R"({"k": 1e400})"s, R"({"seed": -1})"s, R"({"k": 9223372036854775808})"s,
           R"({"setups": []})"s, R"({"setups": ["sim:"]})"s, R"({"extra": 1})"s,
           R"({"state": {"slope\u005fx": 1}})"s,     // an escape: valid, read by the tree
           "{\"k\": 5}\n\n{"s, "{\"k\": 5}\0"s, "[]"s, ""s, "\xEF\xBB\xBF{}"s}) {
    EXPECT_FALSE(protocol::ScanQuery(body, schema).has_value()) << body;
  }
  // The escaped key is still a valid query (through the tree decoder).
  EXPECT_TRUE(DecodeQuery(R"({"state": {"slope\u005fx": 1}})", schema).ok());
}

TEST(QueryScanTest, AgreesWithTheTreeOnGeneratedQueries) {
  const Schema schema = TestSchema();
  QueryGenerator generator(20261213);
  Tally tally;
  for (int i = 0; i < 20000; ++i) {
    Check(generator.Body(), schema, &tally);
    if (testing::Test::HasFatalFailure()) return;
  }
  // Not a test that cannot fail: both decoders accept a good share, and the scanner most of
  // what the tree accepts (it leaves escapes, non-ASCII, byte-order marks, a trailing NUL and
  // numbers outside 64-bit integers and doubles to the tree; SCAN_DEBUG=1 prints those).
  EXPECT_GT(tally.tree_accepted, tally.inputs / 20) << tally.tree_accepted;
  EXPECT_GT(tally.scan_accepted, tally.tree_accepted * 2 / 3)
      << tally.scan_accepted << " of " << tally.tree_accepted;
  std::printf("generated: %d inputs, tree accepted %d, scanner %d\n", tally.inputs,
              tally.tree_accepted, tally.scan_accepted);
}

TEST(QueryScanTest, AgreesWithTheTreeOnMutatedSpecQueries) {
  const Schema schema = TestSchema();
  const std::string spec = kSpecQuery;
  const std::string alphabet = "{}[]:,\" \n0123456789.-+eE\\tfnulrsa_x\x01\x80\xC3\xA9";
  std::mt19937 rng(7);
  auto pick = [&rng](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  Tally tally;
  for (int i = 0; i < 20000; ++i) {
    std::string body = spec;
    const std::size_t edits = 1 + pick(3);
    for (std::size_t e = 0; e < edits && !body.empty(); ++e) {
      std::size_t at = pick(body.size());
      switch (pick(4)) {
        case 0: body.erase(at, 1 + pick(4)); break;
        case 1: body.insert(at, 1, alphabet[pick(alphabet.size())]); break;
        case 2: body[at] = alphabet[pick(alphabet.size())]; break;
        default: {  // copy a span elsewhere (repeats keys and values)
          std::size_t from = pick(body.size());
          body.insert(at, body.substr(from, 1 + pick(30)));
          break;
        }
      }
    }
    Check(body, schema, &tally);
    if (testing::Test::HasFatalFailure()) return;
  }
  EXPECT_GT(tally.tree_accepted, 200) << tally.tree_accepted;
  EXPECT_GT(tally.scan_accepted, tally.tree_accepted / 2)
      << tally.scan_accepted << " of " << tally.tree_accepted;
  std::printf("mutated: %d inputs, tree accepted %d, scanner %d\n", tally.inputs,
              tally.tree_accepted, tally.scan_accepted);
}

}  // namespace
}  // namespace bblib
