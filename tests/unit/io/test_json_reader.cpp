// The JSON reader replay decodes recorded messages with: documents, exact numbers (64-bit
// integers, floats printed with 9 digits and doubles with 17 come back as the same bits), escapes,
// strict errors with the offset, and base64.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "stereonav/io/json_reader.h"

namespace stereonav::io::json {
namespace {

TEST(JsonReader, ReadsADocument) {
  const Value v = parse(R"( {"a": [1, -2.5e3, true, false, null], "s": "x\"\\\/\n\u00e9\ud83d\ude00", "o": {}} )");
  ASSERT_EQ(v.at("a").array().size(), 5u);
  EXPECT_EQ(v.at("a").array()[0].int64(), 1);
  EXPECT_EQ(v.at("a").array()[1].number(), -2500.0);
  EXPECT_TRUE(v.at("a").array()[2].flag());
  EXPECT_FALSE(v.at("a").array()[3].flag());
  EXPECT_TRUE(v.at("a").array()[4].is_null());
  EXPECT_EQ(v.at("s").string(), "x\"\\/\n\xc3\xa9\xf0\x9f\x98\x80");
  EXPECT_EQ(v.at("o").kind, Value::Kind::kObject);
  EXPECT_EQ(v.find("missing"), nullptr);
  EXPECT_THROW(v.at("missing"), JsonError);
  EXPECT_THROW(v.at("s").number(), JsonError);
}

TEST(JsonReader, NumbersComeBackExactly) {
  EXPECT_EQ(parse("9223372036854775807").int64(), INT64_MAX);
  EXPECT_EQ(parse("-9223372036854775808").int64(), INT64_MIN);
  EXPECT_EQ(parse("18446744073709551615").uint64(), UINT64_MAX);
  EXPECT_THROW(parse("9223372036854775808").int64(), JsonError);
  EXPECT_THROW(parse("1.5").int64(), JsonError);
  EXPECT_THROW(parse("-1").uint64(), JsonError);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  for (int i = 0; i < 20000; ++i) {
    const double d = u(rng) * std::pow(10.0, static_cast<double>(i % 13) - 6.0);
    const float f = static_cast<float>(d);
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", d);
    const double back = parse(buf).number();
    EXPECT_EQ(std::memcmp(&back, &d, sizeof d), 0) << buf;
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(f));
    const float fback = static_cast<float>(parse(buf).number());
    EXPECT_EQ(std::memcmp(&fback, &f, sizeof f), 0) << buf;
  }
}

TEST(JsonReader, BadTextIsAnErrorWithItsOffset) {
  for (const char* bad : {"", "{", "[1,]", "{\"a\" 1}", "01", "1.", "-", "\"\\x\"", "\"a", "tru", "{} x", "[1 2]",
                          "\"\\ud800\"", "\"\x01\"", "1e",
                          "{\"a\":1,\"a\":2}"}) {
    EXPECT_THROW(parse(bad), JsonError) << bad;
  }
  try {
    parse("[1, 2, x]");
    FAIL();
  } catch (const JsonError& e) {
    EXPECT_NE(std::string(e.what()).find("offset 7"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse(std::string(100, '[') + std::string(100, ']')), JsonError);  // depth limit
}

TEST(JsonReader, Base64) {
  std::uint8_t out[8];
  EXPECT_EQ(decode_base64("", out, sizeof out), 0);
  EXPECT_EQ(decode_base64("TWFu", out, sizeof out), 3);
  EXPECT_EQ(std::memcmp(out, "Man", 3), 0);
  EXPECT_EQ(decode_base64("TWE=", out, sizeof out), 2);
  EXPECT_EQ(decode_base64("TQ==", out, sizeof out), 1);
  EXPECT_EQ(out[0], 'M');
  EXPECT_EQ(decode_base64("/+8A", out, sizeof out), 3);
  EXPECT_EQ(out[0], 0xff);
  EXPECT_EQ(out[1], 0xef);
  EXPECT_EQ(decode_base64("TWF", out, sizeof out), -1);        // not a multiple of 4
  EXPECT_EQ(decode_base64("TW=u", out, sizeof out), -1);       // padding inside
  EXPECT_EQ(decode_base64("TQ==TWFu", out, sizeof out), -1);   // padding before the end
  EXPECT_EQ(decode_base64("TWFuTWFuTWFu", out, sizeof out), -1);  // does not fit
}

}  // namespace
}  // namespace stereonav::io::json
