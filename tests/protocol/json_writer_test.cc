// The streaming writer against the tree encoder (nlohmann::json): the same text for numbers,
// strings and whole answers, so that the fast answer encoder changed no byte on the wire.
#include "protocol/json_writer.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/query_request.h"
#include "core/schema.h"
#include "protocol/query_json.h"

namespace bblib::protocol {
namespace {

std::string Number(double value) {
  std::string out;
  AppendJsonNumber(out, value);
  return out;
}

// AppendJsonNumber as it was before session 6 (one append per part, no integral shortcut),
// verbatim but for its name: the reference for the faster one.
void ReferenceExponent(std::string& out, int exponent) {
  out.push_back('e');
  out.push_back(exponent < 0 ? '-' : '+');
  const int magnitude = std::abs(exponent);
  if (magnitude < 10) out.push_back('0');
  char text[8];
  auto [end, error] = std::to_chars(text, text + sizeof(text), magnitude);
  (void)error;  // 8 characters hold any double's exponent
  out.append(text, end);
}

void ReferenceNumber(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  if (std::signbit(value)) out.push_back('-');
  value = std::fabs(value);
  if (value == 0) {
    out += "0.0";
    return;
  }
  // Shortest round-trip digits d1.d2...dk e E, then nlohmann::json's layout (its
  // dtoa_impl::format_buffer with min_exp -4 and max_exp 15): with n = E + 1 the position of
  // the decimal point after the first digit,
  //   k <= n <= 15:  digits, n - k zeros, ".0"      (1234.0, 1e+16 is past this)
  //   0 < n <= 15:   digits with a point after n    (12.34)
  //   -4 < n <= 0:   "0." -n zeros, digits          (0.0012)
  //   otherwise:     d[.digits]e+XX                 (1e-05, 1.5e+20)
  char buffer[40];
  auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value,
                                    std::chars_format::scientific);
  if (error != std::errc()) {
    out += "null";  // unreachable: 40 characters hold any double
    return;
  }
  // "d.ddde+XX" or "de-XX": the digits without the point, and the exponent.
  char digit_buffer[24];
  int k = 0;
  const char* p = buffer;
  for (; p < end && *p != 'e'; ++p) {
    if (*p != '.') digit_buffer[k++] = *p;
  }
  int exponent = 0;
  const bool negative = p + 1 < end && p[1] == '-';
  for (const char* q = p + 2; q < end; ++q) exponent = exponent * 10 + (*q - '0');
  if (negative) exponent = -exponent;
  const std::string_view digits(digit_buffer, static_cast<std::size_t>(k));
  const int n = exponent + 1;
  if (k <= n && n <= 15) {
    out += digits;
    out.append(static_cast<std::size_t>(n - k), '0');
    out += ".0";
  } else if (0 < n && n <= 15) {
    out.append(digits.substr(0, static_cast<std::size_t>(n)));
    out.push_back('.');
    out.append(digits.substr(static_cast<std::size_t>(n)));
  } else if (-4 < n && n <= 0) {
    out += "0.";
    out.append(static_cast<std::size_t>(-n), '0');
    out += digits;
  } else {
    out.push_back(digits[0]);
    if (k > 1) {
      out.push_back('.');
      out.append(digits.substr(1));
    }
    ReferenceExponent(out, n - 1);
  }
}

std::string TreeDump(const nlohmann::json& value) {
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

TEST(JsonWriterTest, NumbersHaveTheTreeEncodersNotation) {
  EXPECT_EQ(Number(0.0), "0.0");
  EXPECT_EQ(Number(-0.0), "-0.0");
  EXPECT_EQ(Number(155.0), "155.0");
  EXPECT_EQ(Number(0.08000000000000002), "0.08000000000000002");
  EXPECT_EQ(Number(1e-7), "1e-07");
  EXPECT_EQ(Number(1.5e20), "1.5e+20");
  EXPECT_EQ(Number(0.0012), "0.0012");
  EXPECT_EQ(Number(1e14), "100000000000000.0");
  EXPECT_EQ(Number(1e15), "1e+15");
  EXPECT_EQ(Number(std::numeric_limits<double>::quiet_NaN()), "null");
  EXPECT_EQ(Number(std::numeric_limits<double>::infinity()), "null");

  // Random bit patterns (every exponent) and values of the magnitudes answers carry.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1, 1);
  int compared = 0, same = 0;
  for (int i = 0; i < 200000; ++i) {
    double value;
    if (i % 2 == 0) {
      std::uint64_t bits = rng();
      std::memcpy(&value, &bits, sizeof(value));
      if (!std::isfinite(value)) continue;
    } else {
      value = unit(rng) * std::pow(10.0, static_cast<int>(rng() % 12) - 4);
    }
    const std::string tree = TreeDump(nlohmann::json(value));
    const std::string ours = Number(value);
    // Both round-trip exactly. The tree's Grisu2 digits are not always the shortest or the
    // closest (it may print one more digit, or another last digit), so the texts agree on all
    // but a few values, and where they differ ours is never longer.
    ASSERT_EQ(std::strtod(ours.c_str(), nullptr), value) << ours;
    ASSERT_EQ(std::strtod(tree.c_str(), nullptr), value) << tree;
    ASSERT_LE(ours.size(), tree.size()) << "value " << value << " tree " << tree;
    ++compared;
    if (ours == tree) ++same;
  }
  EXPECT_GT(same, compared * 99 / 100);
}

TEST(JsonWriterTest, NumbersAreTheTextsOfTheFormerWriter) {
  std::vector<double> values = {0.0, -0.0, 1.0, -1.0, 155.0, 1e14, 1e15 - 1, 1e15, 1e15 + 2,
                                -(1e15 - 1), 9007199254740992.0, 123456789012345.0, 0.5, 1e-4,
                                1e-5, 0.00012, 1e21, 1e22, 1e300, 5e-324, 1.5e-300, 2.5, -35.0,
                                std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::denorm_min(),
                                std::numeric_limits<double>::quiet_NaN(),
                                -std::numeric_limits<double>::infinity()};
  std::mt19937_64 rng(6);
  for (int i = 0; i < 300000; ++i) {
    double value = 0;
    switch (i % 4) {
      case 0: {  // any bit pattern
        std::uint64_t bits = rng();
        std::memcpy(&value, &bits, sizeof(value));
        break;
      }
      case 1:  // integers of every size up to 2^60, negative too
        value = static_cast<double>(rng() >> (4 + rng() % 60)) * (rng() % 2 ? 1 : -1);
        break;
      case 2:  // the short decimals and integral values of answers
        value = static_cast<double>(static_cast<std::int64_t>(rng() % 200000) - 100000) /
                std::pow(10.0, static_cast<int>(rng() % 8));
        break;
      default:
        value = std::ldexp(static_cast<double>(rng() % 1000000) / 1e6, static_cast<int>(rng() % 140) - 70);
    }
    values.push_back(value);
  }
  for (double value : values) {
    std::string reference;
    ReferenceNumber(reference, value);
    std::string prefix = "x";
    AppendJsonNumber(prefix, value);  // appends to what is there
    ASSERT_EQ(prefix, "x" + reference) << value;
  }
}

// The short-decimal path (values of at most eight decimal places in [1e-4, 1e7)) and the
// fixed-notation path (other non-integral values in [1e-4, 1e15)) against the reference: such
// decimals of every length and magnitude, their neighbouring doubles (which must not be taken
// for them), values at the ranges' ends, and random doubles of every magnitude there.
TEST(JsonWriterTest, ShortDecimalsAndTheirNeighboursAreTheFormerTexts) {
  std::vector<double> values = {1e-4, std::nextafter(1e-4, 0.0), std::nextafter(1e-4, 1.0),
                                1e7, std::nextafter(1e7, 0.0), 9999999.99999999, 0.99999999,
                                0.00390625, 0.0625, 0.1, 0.2, 0.3, 0.7, 3.1, 45.2, 0.12, 0.08,
                                0.07999999999999999, 0.08000000000000002, 1.00000001,
                                0.30000000000000004, 2.675, 1e-3, 0.00012345678};
  std::mt19937_64 rng(23);
  for (int i = 0; i < 400000; ++i) {
    const int places = 1 + static_cast<int>(rng() % 9);  // 9: beyond the path's eight
    const double scale = std::pow(10.0, places);
    const auto digits = static_cast<double>(rng() % static_cast<std::uint64_t>(1e12));
    double value = std::fmod(digits, 1e7 * scale) / scale;
    switch (i % 4) {
      case 1: value = std::nextafter(value, 0.0); break;
      case 2: value = std::nextafter(value, 1e9); break;
      case 3: value = std::ldexp(static_cast<double>(rng() >> 11), -53) * std::pow(10.0, static_cast<int>(rng() % 12) - 4); break;
      default: break;
    }
    values.push_back(value);
    values.push_back(-value);
  }
  // Non-integral values of every magnitude in [1e-4, 1e15) (the fixed-notation path).
  for (int i = 0; i < 200000; ++i) {
    const double magnitude = std::pow(10.0, -4.0 + 19.0 * static_cast<double>(rng() >> 11) * 0x1.0p-53);
    values.push_back(magnitude * (1 + static_cast<double>(rng() % 1000) / 1000));
  }
  int fast = 0;
  for (double value : values) {
    std::string reference;
    ReferenceNumber(reference, value);
    ASSERT_EQ(Number(value), reference) << value;
    const std::size_t point = reference.find('.');
    fast += reference.find('e') == std::string::npos && reference.size() - point - 1 <= 8 &&
                    reference.substr(point) != ".0"
                ? 1
                : 0;
  }
  EXPECT_GT(fast, 150000);  // the decimals of at most eight places (a quarter, both signs)
}

TEST(JsonWriterTest, StringsAreEscapedLikeTheTreeEncoder) {
  std::string ascii;  // every printable ASCII byte (the copied-as-is path stops at " and \)
  for (char c = 0x20; c < 0x7f; ++c) ascii.push_back(c);
  for (std::string text : {std::string(""), std::string("plain"), ascii, ascii.substr(3, 10),
                           std::string("\x7f"), std::string("quote \" and \\ backslash"),
                           std::string("\b\f\n\r\t"), std::string("\x01\x1f\x7f", 3),
                           std::string("gr\xc3\xbc\xc3\x9f \xe2\x82\xac \xf0\x9f\xa6\xbf")}) {
    std::string ours;
    AppendJsonString(ours, text);
    EXPECT_EQ(ours, TreeDump(nlohmann::json(text))) << text;
  }
  std::string invalid;
  AppendJsonString(invalid, "a\xff" "b");
  EXPECT_EQ(invalid, "\"a\xef\xbf\xbd" "b\"");
}

TEST(JsonWriterTest, ContainersSeparateTheirMembers) {
  JsonWriter w;
  w.BeginObject().Key("a").BeginArray().Int(1).Value(2.5).Null().EndArray();
  w.Key("b").BeginObject().EndObject().Key("c").Bool(true).Key("d").Raw("{\"x\":1}");
  w.EndObject();
  EXPECT_EQ(w.str(), "{\"a\":[1,2.5,null],\"b\":{},\"c\":true,\"d\":{\"x\":1}}");
}

TEST(JsonWriterTest, AnAnswerIsWhatTheTreeEncoderWritesForIt) {
  const Schema schema = ReferenceHexapodSchema();
  Answer answer;
  Choice choice;
  choice.configuration = "walk \"fast\"";
  choice.merge_type = "wta";
  choice.behaviors = {{"z_pattern", 0.5}, {"a_pattern", 1.0}};
  choice.parameters = {{"walking_speed.SpeedX", 155.0}, {"walking_speed.LengthFactor", 0.5},
                       {"body-height", 240.0}, {"body.height", 250.0}};
  answer.choice = choice;
  answer.similarity = 0.9241260501432736;
  for (std::size_t f = schema.performance.size(); f-- > 0;) {
    answer.predicted.push_back({f, 100.0 / static_cast<double>(f + 3), 0.1, 0.0,
                                schema.performance[f].unit});
  }
  Candidate candidate;
  candidate.configuration = "walk \"fast\"";
  candidate.similarity = 0.9241260501432736;
  candidate.state_similarity = 0.9444370039682539;
  candidate.task_similarity = 0.9784941147586981;
  candidate.evaluation = {std::vector<int>(schema.state.size(), 1), "sim", 12, 1};
  candidate.evaluation.context[1] = -1;
  answer.candidates = {candidate, candidate};
  answer.rejected = {{"risky", 0.5, "failure rate 0.40 > 0.20"}};
  for (std::size_t f = 0; f < schema.state.size(); ++f) {
    answer.explain_state.push_back({f, 1.0, 0.01 * static_cast<double>(f), 1e-7});
  }
  answer.explain_task.push_back({2, 0.8, 0.25, 0.2});

  const std::string json = EncodeAnswer(answer, schema);
  // The tree encoder (sorted keys, its number notation) writes the same bytes for the same
  // content: parsing and dumping changes nothing.
  EXPECT_EQ(TreeDump(nlohmann::json::parse(json)), json);
  EXPECT_NE(json.find("\"choice\":{\"behaviors\":{\"a_pattern\":1.0,\"z_pattern\":0.5}"),
            std::string::npos)
      << json;

  answer.choice.reset();
  answer.reason = "no candidate";
  const std::string none = EncodeAnswer(answer, schema);
  EXPECT_EQ(TreeDump(nlohmann::json::parse(none)), none);
  EXPECT_NE(none.find("\"choice\":null"), std::string::npos);
  EXPECT_NE(none.find("\"reason\":\"no candidate\""), std::string::npos);
}

}  // namespace
}  // namespace bblib::protocol
