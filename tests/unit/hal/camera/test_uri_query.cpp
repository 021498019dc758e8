// The camera URI query split and its numbers (uri_query.h), shared by gige:, replay: and uvc:; and
// the cases every scheme must answer the same way through it.
#include <gtest/gtest.h>

#include <string>

#include "stereonav/hal/uri_query.h"

namespace stereonav::hal {
namespace {

TEST(UriQuery, SplitsTargetAndItemsInOrder) {
  const UriQuery q = split_uri_query("cam-L?right=cam-R&fps=30&resend");
  EXPECT_EQ(q.target, "cam-L");
  ASSERT_EQ(q.params.size(), 3u);
  EXPECT_EQ(q.params[0].key, "right");
  EXPECT_EQ(q.params[0].value, "cam-R");
  EXPECT_EQ(q.params[1].item, "fps=30");
  EXPECT_EQ(q.params[2].key, "resend");  // no '=': an empty value, the item kept for messages
  EXPECT_EQ(q.params[2].value, "");
  EXPECT_EQ(q.params[2].item, "resend");
}

TEST(UriQuery, ValueKeepsEverythingAfterTheFirstEquals) {
  const UriQuery q = split_uri_query("d?pixel=a=b&right=");
  ASSERT_EQ(q.params.size(), 2u);
  EXPECT_EQ(q.params[0].key, "pixel");
  EXPECT_EQ(q.params[0].value, "a=b");
  EXPECT_EQ(q.params[1].key, "right");
  EXPECT_EQ(q.params[1].value, "");
  EXPECT_EQ(q.params[1].item, "right=");
}

TEST(UriQuery, NoQueryAndEmptyItems) {
  EXPECT_EQ(split_uri_query("/data/run 1").target, "/data/run 1");
  EXPECT_TRUE(split_uri_query("/data/run1").params.empty());
  EXPECT_TRUE(split_uri_query("dir?").params.empty());
  const UriQuery q = split_uri_query("dir?&scale=16&&rectified=1&");
  ASSERT_EQ(q.params.size(), 2u);
  EXPECT_EQ(q.params[0].key, "scale");
  EXPECT_EQ(q.params[1].key, "rectified");
  EXPECT_EQ(split_uri_query("?a=1").target, "");
  EXPECT_EQ(split_uri_query("a?b?c=1").params[0].key, "b?c");  // only the first '?' splits
}

TEST(UriQuery, RepeatedKeysComeTwiceInOrder) {
  const UriQuery q = split_uri_query("a?fps=10&fps=20");
  ASSERT_EQ(q.params.size(), 2u);
  EXPECT_EQ(q.params[0].value, "10");
  EXPECT_EQ(q.params[1].value, "20");
}

TEST(UriQuery, IntegersAreWholeDecimalsInRange) {
  long n = -1;
  EXPECT_TRUE(parse_uri_int("576", 576L, 16384L, &n));
  EXPECT_EQ(n, 576);
  EXPECT_TRUE(parse_uri_int("0016384", 576L, 16384L, &n));
  EXPECT_EQ(n, 16384);
  n = -1;
  for (const char* bad : {"", "575", "16385", "12ab", "+600", "-600", " 600", "600 ", "0x240", "6e2",
                          "99999999999999999999999"}) {
    EXPECT_FALSE(parse_uri_int(bad, 576L, 16384L, &n)) << "'" << bad << "'";
    EXPECT_EQ(n, -1) << "'" << bad << "' changed the output";
  }
  int i = 0;
  EXPECT_TRUE(parse_uri_int("1000", 1, 1000, &i));
  EXPECT_EQ(i, 1000);
  EXPECT_FALSE(parse_uri_int("1001", 1, 1000, &i));
  EXPECT_FALSE(parse_uri_int("4294967297", 1, 1000, &i));  // would wrap to 1 as a 32-bit int
  EXPECT_EQ(i, 1000);
}

TEST(UriQuery, NumbersAreWholeAndFinite) {
  double d = -1.0;
  EXPECT_TRUE(parse_uri_number("16", &d));
  EXPECT_EQ(d, 16.0);
  EXPECT_TRUE(parse_uri_number("0.5", &d));
  EXPECT_EQ(d, 0.5);
  EXPECT_TRUE(parse_uri_number("2.5e2", &d));
  EXPECT_EQ(d, 250.0);
  d = -1.0;
  for (const char* bad : {"", "fast", "16x", " 16", "inf", "-inf", "nan", "1e400"}) {
    EXPECT_FALSE(parse_uri_number(bad, &d)) << "'" << bad << "'";
    EXPECT_EQ(d, -1.0) << "'" << bad << "' changed the output";
  }
}

TEST(UriQuery, UnknownParameterMessage) {
  EXPECT_EQ(unknown_uri_parameter("replay: ", "fps", "scale, rectified"),
            "replay: unknown parameter 'fps' (known: scale, rectified)");
}

}  // namespace
}  // namespace stereonav::hal
