// Tests for CliArgs: option forms, and every malformed command line giving a UsageError that names the option.
#include "cli/cli_args.h"

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

namespace stereonav::app {
namespace {

const std::vector<OptionSpec> kSpecs = {{"pcd", true}, {"voxel", true}, {"json", false}, {"camera-pitch", true}};

// argv as main() gets it: program name and subcommand first, options from index 2.
class Argv {
 public:
  explicit Argv(std::vector<std::string> options) : strings_{"stereonav", "process"} {
    for (auto& o : options) strings_.push_back(std::move(o));
    for (auto& s : strings_) ptrs_.push_back(s.data());
    ptrs_.push_back(nullptr);
  }
  int argc() const { return static_cast<int>(strings_.size()); }
  char** argv() { return ptrs_.data(); }

 private:
  std::vector<std::string> strings_;
  std::vector<char*> ptrs_;
};

CliArgs parse(std::vector<std::string> options) {
  Argv a(std::move(options));
  return CliArgs(a.argc(), a.argv(), 2, kSpecs);
}

// The UsageError message parsing `options` gives, or "<no error>".
std::string parse_error(std::vector<std::string> options) {
  try {
    parse(std::move(options));
  } catch (const UsageError& e) {
    return e.what();
  }
  return "<no error>";
}

// The UsageError message reading --voxel (given as `text`) as a number in [0, 100] gives, or "<no error>".
std::string number_error(const std::string& text) {
  const CliArgs args = parse({"--voxel", text});
  try {
    args.number("voxel", 0.0, 100.0);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "<no error>";
}

// Expects `text` to contain `fragment`, printing both when it does not.
#define EXPECT_CONTAINS(text, fragment)                                                          \
  do {                                                                                             \
    const std::string text_ = (text);                                                              \
    EXPECT_NE(text_.find(fragment), std::string::npos) << "'" << text_ << "' lacks '" << (fragment) << "'"; \
  } while (0)

TEST(CliArgs, ReadsValuesAndFlags) {
  const CliArgs a = parse({"--pcd", "cloud.pcd", "--json", "--voxel", "0.05"});
  EXPECT_TRUE(a.has("pcd"));
  EXPECT_TRUE(a.has("json"));
  EXPECT_FALSE(a.has("camera-pitch"));
  EXPECT_EQ(a.str("pcd"), std::optional<std::string>("cloud.pcd"));
  EXPECT_EQ(a.str("json"), std::optional<std::string>(""));
  EXPECT_EQ(a.str("camera-pitch"), std::nullopt);
  EXPECT_EQ(a.str_or("camera-pitch", "dflt"), "dflt");
  EXPECT_DOUBLE_EQ(*a.number("voxel", 0.0, 1.0), 0.05);
}

TEST(CliArgs, AcceptsNoOptionsAtAll) {
  const CliArgs a = parse({});
  EXPECT_FALSE(a.has("pcd"));
  EXPECT_EQ(a.number("voxel", 0.0, 1.0), std::nullopt);
  EXPECT_DOUBLE_EQ(a.number_or("voxel", 0.25, 0.0, 1.0), 0.25);
}

TEST(CliArgs, IgnoresArgumentsBeforeFirst) {
  Argv a({"--pcd", "x.pcd"});
  const CliArgs args(a.argc(), a.argv(), 2, kSpecs);  // "stereonav" and "process" are not options
  EXPECT_EQ(args.str("pcd"), std::optional<std::string>("x.pcd"));
}

TEST(CliArgs, AcceptsTheEqualsForm) {
  const CliArgs a = parse({"--pcd=dir/a=b.pcd", "--voxel=0.1", "--camera-pitch=-12"});
  EXPECT_EQ(a.str("pcd"), std::optional<std::string>("dir/a=b.pcd"));  // split at the first '='
  EXPECT_DOUBLE_EQ(*a.number("voxel", 0.0, 1.0), 0.1);
  EXPECT_DOUBLE_EQ(*a.number("camera-pitch", -90.0, 90.0), -12.0);
}

TEST(CliArgs, TakesANegativeNumberAsTheValueOfTheOptionBeforeIt) {
  const CliArgs a = parse({"--camera-pitch", "-12.5"});
  EXPECT_DOUBLE_EQ(*a.number("camera-pitch", -90.0, 90.0), -12.5);
}

TEST(CliArgs, EqualsFormWithNothingAfterItIsAnEmptyValue) {
  const CliArgs a = parse({"--pcd="});
  EXPECT_EQ(a.str("pcd"), std::optional<std::string>(""));
}

TEST(CliArgs, UnknownOptionIsAUsageErrorNamingIt) {
  EXPECT_CONTAINS(parse_error({"--bogus"}), "--bogus");
  EXPECT_CONTAINS(parse_error({"--pcd", "a.pcd", "--no-such-thing=3"}), "--no-such-thing");
  // A prefix of a known option is not that option.
  EXPECT_CONTAINS(parse_error({"--vox", "0.1"}), "--vox");
}

TEST(CliArgs, PositionalArgumentIsAUsageErrorNamingIt) {
  EXPECT_CONTAINS(parse_error({"stray"}), "stray");
  EXPECT_CONTAINS(parse_error({"-v"}), "-v");
  EXPECT_CONTAINS(parse_error({"--"}), "--");
}

TEST(CliArgs, MissingValueIsAUsageErrorNamingTheOption) {
  EXPECT_CONTAINS(parse_error({"--pcd"}), "--pcd");
  EXPECT_CONTAINS(parse_error({"--json", "--voxel"}), "--voxel");
}

TEST(CliArgs, FlagGivenAValueIsAUsageErrorNamingIt) {
  EXPECT_CONTAINS(parse_error({"--json=yes"}), "--json");
}

TEST(CliArgs, RepeatedOptionIsAUsageErrorNamingIt) {
  EXPECT_CONTAINS(parse_error({"--voxel", "0.1", "--voxel", "0.2"}), "--voxel");
  EXPECT_CONTAINS(parse_error({"--voxel=0.1", "--voxel", "0.1"}), "--voxel");
  EXPECT_CONTAINS(parse_error({"--json", "--json"}), "--json");
}

TEST(CliArgs, ParsesPlainDecimalAndExponentNumbers) {
  EXPECT_EQ(number_error("0"), "<no error>");
  EXPECT_EQ(number_error("12.5"), "<no error>");
  EXPECT_EQ(number_error("1e-3"), "<no error>");
  EXPECT_EQ(number_error("+2"), "<no error>");
  const CliArgs a = parse({"--voxel", "2.5e1"});
  EXPECT_DOUBLE_EQ(*a.number("voxel", 0.0, 100.0), 25.0);
}

TEST(CliArgs, GarbageNumberIsAUsageErrorNamingTheOption) {
  EXPECT_CONTAINS(number_error("abc"), "--voxel");
  EXPECT_CONTAINS(number_error(""), "--voxel");
  EXPECT_CONTAINS(number_error("."), "--voxel");
  EXPECT_CONTAINS(number_error("-"), "--voxel");
}

TEST(CliArgs, NumberWithTrailingCharactersIsAUsageErrorNamingTheOption) {
  EXPECT_CONTAINS(number_error("0.05m"), "--voxel");
  EXPECT_CONTAINS(number_error("1,5"), "--voxel");
  EXPECT_CONTAINS(number_error("5 "), "--voxel");
  EXPECT_CONTAINS(number_error("1e"), "--voxel");
}

TEST(CliArgs, InfinityAndNanAreUsageErrorsNamingTheOption) {
  for (const char* s : {"inf", "-inf", "infinity", "INF", "nan", "NaN", "-nan"}) {
    SCOPED_TRACE(s);
    EXPECT_CONTAINS(number_error(s), "--voxel");
  }
}

TEST(CliArgs, NumberOverflowingADoubleIsAUsageErrorNamingTheOption) {
  EXPECT_CONTAINS(number_error("1e999"), "--voxel");
  EXPECT_CONTAINS(number_error("-1e400"), "--voxel");
}

TEST(CliArgs, NumberOutsideTheBoundsIsAUsageErrorNamingTheOption) {
  EXPECT_CONTAINS(number_error("-0.001"), "--voxel");
  EXPECT_CONTAINS(number_error("100.5"), "--voxel");
  EXPECT_CONTAINS(number_error("1e6"), "--voxel");
}

TEST(CliArgs, BoundsAreInclusive) {
  EXPECT_EQ(number_error("100"), "<no error>");
  EXPECT_EQ(number_error("0"), "<no error>");
}

TEST(CliArgs, NumberOrChecksAGivenValueToo) {
  const CliArgs a = parse({"--voxel", "abc"});
  EXPECT_THROW(a.number_or("voxel", 0.05, 0.0, 1.0), UsageError);
  const CliArgs b = parse({"--voxel", "5"});
  EXPECT_THROW(b.number_or("voxel", 0.05, 0.0, 1.0), UsageError);
}

TEST(CliArgs, WholeNumberOptionRefusesAFractionNamingTheOption) {
  const CliArgs a = parse({"--voxel", "2.5"});
  try {
    a.integer("voxel", 1, 100);
    ADD_FAILURE() << "2.5 accepted as a whole number";
  } catch (const UsageError& e) {
    EXPECT_CONTAINS(std::string(e.what()), "--voxel");
  }
  EXPECT_EQ(parse({"--voxel", "7"}).integer("voxel", 1, 100), std::optional<std::int64_t>(7));
  EXPECT_THROW(parse({"--voxel", "0"}).integer("voxel", 1, 100), UsageError);
}

TEST(CliArgs, LeadingWhitespaceIsNotANumber) { EXPECT_CONTAINS(number_error(" 5"), "not a number"); }

TEST(CliArgs, UnderflowIsReportedAsOutOfRangeNotAsGarbage) {
  EXPECT_CONTAINS(number_error("1e-400"), "representable range");
}

}  // namespace
}  // namespace stereonav::app
