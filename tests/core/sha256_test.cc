#include "core/sha256.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "core/behavior.h"
#include "core/canonical.h"

namespace bblib {
namespace {

TEST(Sha256Test, MatchesFipsVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256Test, PaddingBoundaries) {
  // 55, 56 and 64 bytes straddle the one- and two-block padding cases.
  EXPECT_EQ(Sha256Hex(std::string(55, 'a')),
            "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  EXPECT_EQ(Sha256Hex(std::string(56, 'a')),
            "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  EXPECT_EQ(Sha256Hex(std::string(64, 'a')),
            "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

TEST(CanonicalTest, NumbersInShortestRoundTripForm) {
  EXPECT_EQ(FormatNumber(50), "50");
  EXPECT_EQ(FormatNumber(0.51), "0.51");
  EXPECT_EQ(FormatNumber(-0.0), "0");
  EXPECT_EQ(FormatNumber(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(FormatNumber(1e-7), "1e-07");
  EXPECT_EQ(JsonQuote("a\"b\\c\n\x01"), "\"a\\\"b\\\\c\\n\\u0001\"");
}

// Every byte, alone and between plain runs, against the character-at-a-time form JsonQuote had
// before it appended runs (content digests depend on these bytes), and AppendJsonQuote /
// AppendNumber append exactly JsonQuote / FormatNumber.
TEST(CanonicalTest, QuotingEveryByteMatchesTheCharacterAtATimeForm) {
  auto reference = [](std::string_view text) {
    std::string out = "\"";
    for (char c : text) {
      auto byte = static_cast<unsigned char>(c);
      switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        case '\r': out += "\\r"; break;
        case '\t': out += "\\t"; break;
        default:
          if (byte < 0x20) {
            char escaped[8];
            std::snprintf(escaped, sizeof(escaped), "\\u%04x", byte);
            out += escaped;
          } else {
            out.push_back(c);
          }
      }
    }
    return out + "\"";
  };
  std::string all;
  for (int b = 0; b < 256; ++b) {
    const std::string one(1, static_cast<char>(b));
    EXPECT_EQ(JsonQuote(one), reference(one)) << b;
    EXPECT_EQ(JsonQuote("ab" + one + "cd" + one), reference("ab" + one + "cd" + one)) << b;
    all += one;
  }
  EXPECT_EQ(JsonQuote(all), reference(all));
  EXPECT_EQ(JsonQuote(""), "\"\"");
  std::string out = "x";
  AppendJsonQuote(out, all);
  EXPECT_EQ(out, "x" + JsonQuote(all));
  for (double v : {0.0, -0.0, 50.0, 0.51, 1e-7, -123.456789012345678, 2.5e21, 0.1 + 0.2}) {
    std::string number = "y";
    AppendNumber(number, v);
    EXPECT_EQ(number, "y" + FormatNumber(v)) << v;
  }
}

}  // namespace
}  // namespace bblib

namespace bblib {
namespace {

TEST(CanonicalTest, Utf8Validation) {
  std::size_t bad = 99;
  EXPECT_TRUE(IsValidUtf8("plain ascii"));
  EXPECT_TRUE(IsValidUtf8("\xc2\xb0/s and \xe2\x82\xac and \xf0\x9f\xa6\xbf"));
  EXPECT_FALSE(IsValidUtf8("INM\xff\xffPUT", &bad));
  EXPECT_EQ(bad, 3u);
  EXPECT_FALSE(IsValidUtf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(IsValidUtf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(IsValidUtf8("\xf4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_FALSE(IsValidUtf8("\xe2\x82"));          // truncated
  EXPECT_EQ(ValidateName("a\xff", "/name").code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace bblib
