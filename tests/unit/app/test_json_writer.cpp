// Tests for the app's JsonWriter: nesting and commas, string escaping, non-finite numbers, exact integers.
#include "out/json_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>

namespace stereonav::app {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(JsonWriter, EmptyObjectAndEmptyArray) {
  JsonWriter o;
  o.begin_object().end_object();
  EXPECT_EQ(o.str(), "{}");
  JsonWriter a;
  a.begin_array().end_array();
  EXPECT_EQ(a.str(), "[]");
}

TEST(JsonWriter, StringLiteralIsWrittenAsTextNotAsBool) {
  JsonWriter w;
  w.begin_object().value("frame", "robot").end_object();
  EXPECT_EQ(w.str(), "{\"frame\":\"robot\"}");
}

TEST(JsonWriter, SeparatesMembersWithCommasAndNoTrailingComma) {
  JsonWriter w;
  w.begin_object();
  w.value("a", std::uint64_t{1});
  w.value("b", true);
  w.value("c", std::string("x"));
  w.null("d");
  w.end_object();
  EXPECT_EQ(w.str(), R"({"a":1,"b":true,"c":"x","d":null})");
}

TEST(JsonWriter, NestsObjectsAndArraysWithCommasBetweenContainers) {
  JsonWriter w;
  w.begin_object();
  w.begin_object("empty").end_object();
  w.begin_array("list");
  w.value(nullptr, std::uint64_t{1});
  w.begin_array().end_array();
  w.begin_object();
  w.value("k", false);
  w.end_object();
  w.begin_array();
  w.value(nullptr, std::int64_t{-2});
  w.null(nullptr);
  w.end_array();
  w.end_array();
  w.begin_object("inner");
  w.begin_object("deeper");
  w.value("x", 0.5);
  w.end_object();
  w.value("after", std::uint64_t{7});
  w.end_object();
  w.value("last", std::string("end"));
  w.end_object();
  EXPECT_EQ(w.str(),
            R"({"empty":{},"list":[1,[],{"k":false},[-2,null]],"inner":{"deeper":{"x":0.5},"after":7},"last":"end"})");
}

TEST(JsonWriter, TopLevelArrayTakesValuesWithoutKeys) {
  JsonWriter w;
  w.begin_array();
  w.value(nullptr, 1.5);
  w.value(nullptr, std::string("s"));
  w.value(nullptr, false);
  w.null(nullptr);
  w.end_array();
  EXPECT_EQ(w.str(), R"([1.5,"s",false,null])");
}

TEST(JsonWriter, EscapesQuotesAndBackslashInValuesAndKeys) {
  JsonWriter w;
  w.begin_object();
  w.value("say \"hi\"", std::string(R"(C:\dir\"file")"));
  w.end_object();
  EXPECT_EQ(w.str(), R"({"say \"hi\"":"C:\\dir\\\"file\""})");
}

TEST(JsonWriter, EscapesEveryControlCharacter) {
  EXPECT_EQ(json_escape("a\nb\tc\rd"), R"(a\nb\tc\rd)");
  EXPECT_EQ(json_escape("\b\f"), R"(\u0008\u000c)");
  EXPECT_EQ(json_escape("\x01\x1f"), R"(\u0001\u001f)");
  EXPECT_EQ(json_escape(std::string("a\0b", 3)), R"(a\u0000b)");
  // Every byte below 0x20 comes out as an escape: no raw control character survives.
  for (int c = 0; c < 0x20; ++c) {
    const std::string e = json_escape(std::string(1, static_cast<char>(c)));
    ASSERT_GE(e.size(), 2u) << "byte " << c;
    EXPECT_EQ(e[0], '\\') << "byte " << c;
    for (const char ch : e) EXPECT_GE(static_cast<unsigned char>(ch), 0x20u) << "byte " << c;
  }
}

TEST(JsonWriter, LeavesPrintableAsciiAndUtf8Untouched) {
  EXPECT_EQ(json_escape("plain /text/ 123 ~"), "plain /text/ 123 ~");
  EXPECT_EQ(json_escape("\xc3\xa9t\xc3\xa9 \xe2\x82\xac"), "\xc3\xa9t\xc3\xa9 \xe2\x82\xac");  // été €
  EXPECT_EQ(json_escape(""), "");
}

TEST(JsonWriter, WritesNonFiniteDoublesAsNull) {
  JsonWriter w;
  w.begin_array();
  w.value(nullptr, kNaN);
  w.value(nullptr, kInf);
  w.value(nullptr, -kInf);
  w.value(nullptr, 1.0);
  w.end_array();
  EXPECT_EQ(w.str(), "[null,null,null,1]");
}

TEST(JsonWriter, WritesDoublesAsJsonNumbers) {
  const auto one = [](double v) {
    JsonWriter w;
    w.begin_array();
    w.value(nullptr, v);
    w.end_array();
    return w.str();
  };
  EXPECT_EQ(one(0.0), "[0]");
  EXPECT_EQ(one(-0.25), "[-0.25]");
  EXPECT_EQ(one(1e20), "[1e+20]");
  EXPECT_EQ(one(1.5e-7), "[1.5e-07]");
}

TEST(JsonWriter, DoublesOfFloatValuesReadBackToTheSameFloat) {
  // The app prints float results (normals, plane d) through value(double): 9 significant digits
  // are what makes every float survive the text round trip.
  const float samples[] = {0.800000072f, -0.978147626f, 0.2079117f, 1.0f / 3.0f, 123456.789f,
                           std::numeric_limits<float>::min(), std::numeric_limits<float>::max(),
                           std::numeric_limits<float>::denorm_min()};
  for (const float f : samples) {
    JsonWriter w;
    w.begin_array();
    w.value(nullptr, static_cast<double>(f));
    w.end_array();
    const std::string s = w.str().substr(1, w.str().size() - 2);
    EXPECT_EQ(static_cast<float>(std::strtod(s.c_str(), nullptr)), f) << s;
  }
}

TEST(JsonWriter, WritesUnsignedIntegersExactlyUpToTwoToThe64MinusOne) {
  JsonWriter w;
  w.begin_array();
  w.value(nullptr, std::uint64_t{0});
  w.value(nullptr, std::uint64_t{9007199254740993ull});  // 2^53 + 1: not a double
  w.value(nullptr, std::numeric_limits<std::uint64_t>::max());
  w.end_array();
  EXPECT_EQ(w.str(), "[0,9007199254740993,18446744073709551615]");
}

TEST(JsonWriter, WritesSignedIntegersExactlyAtBothLimits) {
  JsonWriter w;
  w.begin_array();
  w.value(nullptr, std::numeric_limits<std::int64_t>::min());
  w.value(nullptr, std::int64_t{-1});
  w.value(nullptr, std::numeric_limits<std::int64_t>::max());
  w.end_array();
  EXPECT_EQ(w.str(), "[-9223372036854775808,-1,9223372036854775807]");
}

TEST(JsonWriter, WritesBooleansAndNull) {
  JsonWriter w;
  w.begin_object();
  w.value("t", true);
  w.value("f", false);
  w.null("n");
  w.end_object();
  EXPECT_EQ(w.str(), R"({"t":true,"f":false,"n":null})");
}

}  // namespace
}  // namespace stereonav::app
