// Tests for the YAML subset reader: the tree it builds, scalar forms, typed getters, and every
// refused feature or syntax error reported with its line.
#include "stereonav/io/yaml_subset.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "in_child.h"
#include "thrown.h"

namespace {

namespace fs = std::filesystem;
using stereonav::io::yaml::Node;
using stereonav::io::yaml::parse;
using stereonav::io::yaml::read_file;
using stereonav::io::yaml::YamlError;

Node doc(const std::string& text) { return parse(text, "test.yaml"); }

// The YamlError message parsing `text` gives, or "" when it parses.
std::string parse_error(const std::string& text) {
  try {
    doc(text);
  } catch (const YamlError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_YAML_ERROR(text, fragment)                                             \
  do {                                                                                \
    const std::string msg_ = parse_error(text);                                       \
    EXPECT_NE(msg_.find(fragment), std::string::npos) << "message: '" << msg_ << "'"; \
  } while (0)

// The message a getter throws, or "" when it returns.
template <typename F>
std::string getter_error(F&& f) {
  return stereonav::test::thrown_message<YamlError>(f);
}

// ---- tree ----------------------------------------------------------------------------------------

TEST(YamlTree, NestedMappingsKeepKeyOrderPathsAndLines) {
  const Node root = doc(
      "# robot config\n"
      "robot:\n"
      "  name: rover\n"
      "  wheels:\n"
      "    radius: 0.1\n"
      "    base: 0.5\n"
      "\n"
      "rate: 20\n");
  ASSERT_TRUE(root.is_mapping());
  ASSERT_EQ(root.size(), 2u);
  EXPECT_EQ(root.children()[0].key(), "robot");
  EXPECT_EQ(root.children()[1].key(), "rate");
  const Node& wheels = root.at("robot").at("wheels");
  ASSERT_TRUE(wheels.is_mapping());
  EXPECT_EQ(wheels.children()[0].key(), "radius");
  EXPECT_EQ(wheels.children()[1].key(), "base");
  EXPECT_EQ(wheels.at("base").path(), "robot.wheels.base");
  EXPECT_EQ(wheels.at("base").line(), 6);
  EXPECT_EQ(wheels.line(), 5);
  EXPECT_EQ(root.at("robot").line(), 3);
  EXPECT_EQ(root.at("rate").line(), 8);
  EXPECT_EQ(root.at("robot").at("name").as_string(), "rover");
  EXPECT_EQ(root.at("rate").as_int(), 20);
  EXPECT_EQ(root.source(), "test.yaml");
}

TEST(YamlTree, KeysMayBeQuotedAndContainSpacesAndColons) {
  const Node root = doc("'a: b': 1\n\"c d\": 2\nhttp://x: 3\ne f: 4\n");
  EXPECT_EQ(root.at("a: b").as_int(), 1);
  EXPECT_EQ(root.at("c d").as_int(), 2);
  EXPECT_EQ(root.at("http://x").as_int(), 3);
  EXPECT_EQ(root.at("e f").as_int(), 4);
}

TEST(YamlTree, BlockSequenceOfScalars) {
  const Node root = doc("list:\n  - 1\n  - two\n  - '3'\n");
  const Node& l = root.at("list");
  ASSERT_TRUE(l.is_sequence());
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(l[0].as_int(), 1);
  EXPECT_EQ(l[1].as_string(), "two");
  EXPECT_TRUE(l[2].quoted());
  EXPECT_EQ(l[2].path(), "list[2]");
  EXPECT_EQ(l[2].line(), 4);
}

TEST(YamlTree, BlockSequenceMayStartAtTheKeysIndentation) {
  const Node root = doc("list:\n- a\n- b\nnext: 1\n");
  ASSERT_EQ(root.at("list").size(), 2u);
  EXPECT_EQ(root.at("list")[1].as_string(), "b");
  EXPECT_EQ(root.at("next").as_int(), 1);
}

TEST(YamlTree, BlockSequenceOfMappings) {
  const Node root = doc(
      "obstacles:\n"
      "  - name: box\n"
      "    size: [1, 2]\n"
      "  - name: pole\n"
      "    pose:\n"
      "      x: 3\n"
      "  -\n"
      "    name: late\n");
  const Node& o = root.at("obstacles");
  ASSERT_EQ(o.size(), 3u);
  EXPECT_EQ(o[0].at("name").as_string(), "box");
  EXPECT_EQ(o[0].at("size").as_doubles(), (std::vector<double>{1, 2}));
  EXPECT_EQ(o[1].at("pose").at("x").as_int(), 3);
  EXPECT_EQ(o[1].at("pose").at("x").path(), "obstacles[1].pose.x");
  EXPECT_EQ(o[2].at("name").as_string(), "late");
}

TEST(YamlTree, NestedBlockSequences) {
  const Node root = doc("- - 1\n  - 2\n- - 3\n");
  ASSERT_TRUE(root.is_sequence());
  ASSERT_EQ(root.size(), 2u);
  EXPECT_EQ(root[0].as_doubles(), (std::vector<double>{1, 2}));
  EXPECT_EQ(root[1].as_doubles(), (std::vector<double>{3}));
}

TEST(YamlTree, FlowSequencesOfScalars) {
  const Node root = doc("a: [1, 'two, three', \"four\", five six]\nb: []\nc: [ 1 , 2 , ]\nd: [x,~]\n");
  const Node& a = root.at("a");
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[1].as_string(), "two, three");
  EXPECT_EQ(a[2].as_string(), "four");
  EXPECT_EQ(a[3].as_string(), "five six");
  EXPECT_EQ(a[3].path(), "a[3]");
  EXPECT_TRUE(root.at("b").is_sequence());
  EXPECT_EQ(root.at("b").size(), 0u);
  EXPECT_EQ(root.at("c").as_doubles(), (std::vector<double>{1, 2}));
  EXPECT_TRUE(root.at("d")[1].is_null());
}

TEST(YamlTree, EmptyValuesTildeAndNullAreNull) {
  const Node root = doc("a:\nb: ~\nc: null\nd: 'null'\ne: NULL\n");
  EXPECT_TRUE(root.at("a").is_null());
  EXPECT_TRUE(root.at("b").is_null());
  EXPECT_TRUE(root.at("c").is_null());
  EXPECT_TRUE(root.at("d").is_scalar());  // quoted: a string
  EXPECT_EQ(root.at("d").as_string(), "null");
  EXPECT_TRUE(root.at("e").is_null());
}

TEST(YamlTree, EmptyDocumentIsNull) {
  EXPECT_TRUE(doc("").is_null());
  EXPECT_TRUE(doc("# nothing\n\n---\n").is_null());
}

TEST(YamlTree, DefaultConstructedNodeIsNullWithAGenericSource) {
  const Node n;
  EXPECT_TRUE(n.is_null());
  EXPECT_EQ(n.source(), "yaml");
  EXPECT_EQ(getter_error([&] { n.as_int(); }), "yaml:0: the document: expected an integer, found no value");
}

TEST(YamlTree, TopLevelScalarDocument) {
  EXPECT_EQ(doc("hello\n").as_string(), "hello");
}

TEST(YamlTree, FindAndHas) {
  const Node root = doc("a: 1\n");
  EXPECT_TRUE(root.has("a"));
  EXPECT_FALSE(root.has("b"));
  EXPECT_EQ(root.find("b"), nullptr);
  EXPECT_EQ(root.at("a").find("x"), nullptr);  // a scalar has no keys
}

// ---- scalars, comments, markers ----------------------------------------------------------------

TEST(YamlScalars, SingleQuotedDoublesItsQuote) {
  const Node root = doc("a: 'it''s # not a comment'\n");
  EXPECT_EQ(root.at("a").as_string(), "it's # not a comment");
  EXPECT_TRUE(root.at("a").quoted());
}

TEST(YamlScalars, DoubleQuotedEscapes) {
  const Node root = doc("a: \"t\\tn\\nq\\\"b\\\\x\\x41u\\u00e9U\\U0001F600 \\/\"\n");
  EXPECT_EQ(root.at("a").as_string(), "t\tn\nq\"b\\xAu\xC3\xA9U\xF0\x9F\x98\x80 /");
}

TEST(YamlScalars, CommentsNeedPrecedingSpaceAndAreNotInsideQuotes) {
  const Node root = doc("a: b#c # comment\nb: \"x # y\" # z\nc: don't # quote inside a plain scalar\n# full line\n");
  EXPECT_EQ(root.at("a").as_string(), "b#c");
  EXPECT_EQ(root.at("b").as_string(), "x # y");
  EXPECT_EQ(root.at("c").as_string(), "don't");
  EXPECT_EQ(root.size(), 3u);
}

TEST(YamlScalars, DocumentStartMarkerCrlfAndBomAreAccepted) {
  const Node root = doc("\xEF\xBB\xBF# header\r\n---\r\na: 1\r\nb:\r\n  - x\r\n");
  EXPECT_EQ(root.at("a").as_int(), 1);
  EXPECT_EQ(root.at("b")[0].as_string(), "x");
  EXPECT_EQ(root.at("a").line(), 3);
}

TEST(YamlScalars, TrailingBlanksAndTabsAfterValuesAreTrimmed) {
  const Node root = doc("a: v \t\nb:\tw\n");
  EXPECT_EQ(root.at("a").as_string(), "v");
  EXPECT_EQ(root.at("b").as_string(), "w");
}

// ---- typed getters -------------------------------------------------------------------------------

TEST(YamlGetters, DoublesInEveryNotation) {
  const Node root = doc("a: [0.05, -10, +1.5, .5, 1e-3, 2E2, .inf, -.Inf, .NaN, '7.5']\n");
  const std::vector<double> v = root.at("a").as_doubles();
  ASSERT_EQ(v.size(), 10u);
  EXPECT_EQ(v[0], 0.05);
  EXPECT_EQ(v[1], -10.0);
  EXPECT_EQ(v[2], 1.5);
  EXPECT_EQ(v[3], 0.5);
  EXPECT_EQ(v[4], 1e-3);
  EXPECT_EQ(v[5], 200.0);
  EXPECT_TRUE(std::isinf(v[6]) && v[6] > 0);
  EXPECT_TRUE(std::isinf(v[7]) && v[7] < 0);
  EXPECT_TRUE(std::isnan(v[8]));
  EXPECT_EQ(v[9], 7.5);
}

TEST(YamlGetters, BadNumbersNameThePathAndLine) {
  const Node root = doc("x: 1\norigin: [1, abc, 3]\nw: inf\nbig: 1e999\nd: 1.5.2\n");
  std::string msg = getter_error([&] { root.at("origin").as_doubles(); });
  EXPECT_NE(msg.find("test.yaml:2: 'origin[1]': expected a number, found 'abc'"), std::string::npos) << msg;
  msg = getter_error([&] { root.at("w").as_double(); });  // YAML spells infinity .inf
  EXPECT_NE(msg.find("'w': expected a number"), std::string::npos) << msg;
  msg = getter_error([&] { root.at("big").as_double(); });
  EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
  msg = getter_error([&] { root.at("d").as_double(); });
  EXPECT_NE(msg.find("test.yaml:5: 'd': expected a number, found '1.5.2'"), std::string::npos) << msg;
}

TEST(YamlGetters, Integers) {
  const Node root = doc("a: 42\nb: -3\nc: +7\nd: 4.5\ne: 99999999999\nf: 0x10\n");
  EXPECT_EQ(root.at("a").as_int(), 42);
  EXPECT_EQ(root.at("b").as_int(), -3);
  EXPECT_EQ(root.at("c").as_int(), 7);
  EXPECT_NE(getter_error([&] { root.at("d").as_int(); }).find("'d': expected an integer, found '4.5'"),
            std::string::npos);
  EXPECT_NE(getter_error([&] { root.at("e").as_int(); }).find("out of range"), std::string::npos);
  EXPECT_NE(getter_error([&] { root.at("f").as_int(); }).find("expected an integer"), std::string::npos);
}

TEST(YamlGetters, Booleans) {
  const Node root = doc("a: true\nb: False\nc: yes\nd: off\ne: 2\n");
  EXPECT_TRUE(root.at("a").as_bool());
  EXPECT_FALSE(root.at("b").as_bool());
  EXPECT_TRUE(root.at("c").as_bool());
  EXPECT_FALSE(root.at("d").as_bool());
  EXPECT_NE(getter_error([&] { root.at("e").as_bool(); }).find("'e': expected true or false, found '2'"),
            std::string::npos);
}

TEST(YamlGetters, WrongKindsAreNamed) {
  const Node root = doc("m:\n  k: 1\ns: [1]\nn:\nv: 3\n");
  EXPECT_NE(getter_error([&] { root.at("m").as_string(); }).find("test.yaml:2: 'm': expected a string, found a mapping"),
            std::string::npos);
  EXPECT_NE(getter_error([&] { root.at("s").as_double(); }).find("'s': expected a number, found a sequence"),
            std::string::npos);
  EXPECT_NE(getter_error([&] { root.at("n").as_double(); }).find("'n': expected a number, found no value"),
            std::string::npos);
  EXPECT_NE(getter_error([&] { root.at("v").as_doubles(); }).find("expected a sequence of numbers, found a scalar"),
            std::string::npos);
  EXPECT_NE(getter_error([&] { root.at("s")[3]; }).find("'s': index 3 out of range (1 items)"), std::string::npos);
}

TEST(YamlGetters, MissingKeyNamesTheFullPathAndTheMappingsLine) {
  const Node root = doc("a: 1\nrobot:\n  wheels:\n    radius: 0.1\n");
  std::string msg = getter_error([&] { root.at("robot").at("wheels").at("base"); });
  EXPECT_NE(msg.find("test.yaml:4: missing key 'robot.wheels.base'"), std::string::npos) << msg;
  msg = getter_error([&] { root.at("resolution"); });
  EXPECT_NE(msg.find("test.yaml:1: missing key 'resolution'"), std::string::npos) << msg;
  msg = getter_error([&] { root.at("a").at("b"); });
  EXPECT_NE(msg.find("expected a mapping holding 'a.b', found a scalar"), std::string::npos) << msg;
}

TEST(YamlGetters, FailLetsCallersReportValidationErrorsAtTheValue) {
  const Node root = doc("a: 1\nresolution: -2\n");
  const std::string msg = getter_error([&] { root.at("resolution").fail("must be positive"); });
  EXPECT_EQ(msg, "test.yaml:2: 'resolution': must be positive");
}

// ---- refused features and syntax errors ----------------------------------------------------------

TEST(YamlErrors, UnsupportedFeaturesAreNamedWithTheirLine) {
  EXPECT_YAML_ERROR("a: 1\nb: &anchor 2\n", "test.yaml:2: anchors ('&') are not supported");
  EXPECT_YAML_ERROR("a: 1\nb: *anchor\n", "test.yaml:2: aliases ('*') are not supported");
  EXPECT_YAML_ERROR("a: !!float 1\n", "test.yaml:1: tags ('!') are not supported");
  EXPECT_YAML_ERROR("a: {x: 1}\n", "test.yaml:1: flow mappings");
  EXPECT_YAML_ERROR("a: [x: 1]\n", "flow mappings");
  EXPECT_YAML_ERROR("a: [1, {x: 1}]\n", "unexpected '{'");
  EXPECT_YAML_ERROR("a: |\n  text\n", "test.yaml:1: block scalars");
  EXPECT_YAML_ERROR("a: >\n  text\n", "block scalars");
  EXPECT_YAML_ERROR("a: 1\n---\nb: 2\n", "test.yaml:2: multiple documents are not supported");
  EXPECT_YAML_ERROR("---\na: 1\n---\n", "test.yaml:3: multiple documents");
  EXPECT_YAML_ERROR("a: 1\n...\n", "test.yaml:2: document end marker");
  EXPECT_YAML_ERROR("%YAML 1.2\n---\na: 1\n", "test.yaml:1: directives");
  EXPECT_YAML_ERROR("? complex\n: value\n", "complex keys");
  EXPECT_YAML_ERROR("a: [[1, 2]]\n", "nested flow sequences are not supported");
  EXPECT_YAML_ERROR("--- a: 1\n", "content on the '---' line");
  EXPECT_YAML_ERROR("a: @x\n", "reserved");
}

TEST(YamlErrors, SyntaxErrorsNameTheirLine) {
  EXPECT_YAML_ERROR("a: 1\n\tb: 2\n", "test.yaml:2: tab in indentation");
  EXPECT_YAML_ERROR("a:\n    b: 1\n  c: 2\n", "test.yaml:3: bad indentation");
  EXPECT_YAML_ERROR("a: 1\n  b: 2\n", "test.yaml:2: unexpected indentation");
  EXPECT_YAML_ERROR("a: 1\nb: 2\na: 3\n", "test.yaml:3: duplicate key 'a' (first on line 1)");
  EXPECT_YAML_ERROR("a: 'open\n", "test.yaml:1: unterminated quoted scalar");
  EXPECT_YAML_ERROR("a: \"open\n", "unterminated quoted scalar");
  EXPECT_YAML_ERROR("a: [1, 2\n", "test.yaml:1: flow sequence not closed on this line");
  EXPECT_YAML_ERROR("a: [1,, 2]\n", "empty entry in flow sequence");
  EXPECT_YAML_ERROR("a: [1, 2] x\n", "unexpected text 'x' after flow sequence");
  EXPECT_YAML_ERROR("a: [1, 'x' 2]\n", "expected ',' or ']'");
  EXPECT_YAML_ERROR("a: 'x' y\n", "unexpected text ' y' after quoted scalar");
  EXPECT_YAML_ERROR("a: b: c\n", "test.yaml:1: a mapping cannot start on the same line");
  EXPECT_YAML_ERROR("a: 1\njust text\n", "test.yaml:2: expected 'key: value'");
  EXPECT_YAML_ERROR("a: 1\n- x\n", "test.yaml:2: sequence entry where a mapping key was expected");
  EXPECT_YAML_ERROR("- a\n  b\n", "test.yaml:2: unexpected indentation after sequence item");
  EXPECT_YAML_ERROR("- a\nb: 1\n", "test.yaml:2: unexpected 'b: 1'");
  EXPECT_YAML_ERROR("a: \"\\q\"\n", "unknown escape '\\q'");
  EXPECT_YAML_ERROR("a: \"\\u12\"\n", "truncated escape");
  EXPECT_YAML_ERROR("a: \"\\uD800\"\n", "not a Unicode code point");
  EXPECT_YAML_ERROR(": 1\n", "empty mapping key");
  EXPECT_YAML_ERROR("-\tx\n", "tab after '-'");
  EXPECT_YAML_ERROR("a:\n  - 1\n    - 2\n", "test.yaml:3: unexpected indentation");
}

TEST(YamlErrors, ReadFileNamesAMissingFileOrADirectory) {
  try {
    read_file("/no/such/dir/config.yaml");
    FAIL() << "expected YamlError";
  } catch (const YamlError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/dir/config.yaml: cannot open"), std::string::npos) << e.what();
  }
  try {
    read_file(::testing::TempDir());
    FAIL() << "expected YamlError";
  } catch (const YamlError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

TEST(YamlErrors, ReadFileErrorsStartWithThePath) {
  const std::string path = (fs::path(::testing::TempDir()) / ("yaml_" + std::to_string(::getpid()) + ".yaml")).string();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("a: 1\nb: [1\n", f);
    std::fclose(f);
  }
  try {
    read_file(path);
    FAIL() << "expected YamlError";
  } catch (const YamlError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":2: ", 0), 0u) << e.what();
  }
  std::error_code ec;
  fs::remove(path, ec);
}

TEST(YamlErrors, RandomMutationsOnlyEverThrowYamlError) {
  // Corrupting a valid file anywhere must give a tree or a YamlError, never a crash or an
  // out-of-bounds read (the sanitizer build checks the latter).
  const std::string base =
      "---\n# c\nimage: 'a b.pgm'\nresolution: 0.05\norigin: [-10, -10.5, 0]\nlist:\n- x: 1\n  y: \"q\\n\"\n"
      "- - 2\n  - 3\nm:\n  n:\n    o: ~\n";
  ASSERT_TRUE(doc(base).is_mapping());
  const char alphabet[] = " \t\n:-#'\"[],{}&*!|>?%\\xab0.";
  std::mt19937 rng(7);
  for (int trial = 0; trial < 4000; ++trial) {
    std::string s = base;
    for (int k = 0; k < 3; ++k) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 3) {
        case 0: s[at] = alphabet[rng() % (sizeof(alphabet) - 1)]; break;
        case 1: s.erase(at, 1); break;
        default: s.insert(at, 1, alphabet[rng() % (sizeof(alphabet) - 1)]); break;
      }
    }
    try {
      doc(s);
    } catch (const YamlError&) {
    }
  }
}

// ---- limits: nesting depth and input size -------------------------------------------------------

// The documented limits (docs/formats-map.md): collections nested at most 64 deep, 1 MiB of text.
constexpr int kDepthLimit = stereonav::io::yaml::kMaxDepth;
constexpr std::size_t kSizeLimit = stereonav::io::yaml::kMaxInputBytes;
static_assert(kDepthLimit == 64 && kSizeLimit == std::size_t{1} << 20, "the messages below name these values");

// `levels` block sequences nested on one line ("- - - x"), the form that crashed the old parser.
std::string nested_sequences(int levels, const std::string& leaf = "x") {
  std::string s;
  s.reserve(static_cast<std::size_t>(levels) * 2 + leaf.size() + 1);
  for (int i = 0; i < levels; ++i) s += "- ";
  return s + leaf + "\n";
}

// `levels` block mappings nested by indentation ("a:\n  a:\n    a: 1").
std::string nested_mappings(int levels) {
  std::string s;
  for (int i = 0; i < levels; ++i) s += std::string(static_cast<std::size_t>(2 * i), ' ') + (i + 1 < levels ? "a:\n" : "a: 1\n");
  return s;
}

// What parsing `text` does in a child process, so that a crash fails this test only.
struct ChildParse {
  bool exited = false;      // false: killed by a signal (the crash this guards against)
  std::string outcome;      // "ok" or the YamlError message
  long peak_growth_kib = -1;  // growth of the child's peak resident size while parsing
};

ChildParse parse_in_child(const std::string& text) {
  const stereonav::test::ChildOutcome c = stereonav::test::in_child([&text] {
    rusage before{}, after{};
    ::getrusage(RUSAGE_SELF, &before);
    std::string outcome = "ok";
    try {
      (void)doc(text);
    } catch (const YamlError& e) {
      outcome = e.what();
    }
    ::getrusage(RUSAGE_SELF, &after);
    return std::to_string(after.ru_maxrss - before.ru_maxrss) + "\n" + outcome;
  });
  ChildParse r;
  r.exited = c.exited;
  const std::size_t nl = c.text.find('\n');
  if (r.exited && nl != std::string::npos) {
    r.peak_growth_kib = std::stol(c.text.substr(0, nl));
    r.outcome = c.text.substr(nl + 1);
  }
  return r;
}

TEST(YamlLimits, ThirtyThousandNestedSequencesOnOneLineAreRefusedNotACrash) {
  const ChildParse r = parse_in_child(nested_sequences(30000));
  ASSERT_TRUE(r.exited) << "the parser crashed on a 30000-deep line";
  EXPECT_NE(r.outcome.find("test.yaml:1: nesting deeper than 64"), std::string::npos) << r.outcome;
  // Refused at the limit, before the rest of the line is parsed: no memory to speak of.
  EXPECT_LT(r.peak_growth_kib, 8 * 1024);
}

TEST(YamlLimits, NestingAtTheLimitParsesAndOneMoreLevelIsRefused) {
  const Node seq = doc(nested_sequences(kDepthLimit));
  const Node* n = &seq;
  for (int i = 0; i < kDepthLimit; ++i) {
    ASSERT_TRUE(n->is_sequence()) << "level " << i;
    ASSERT_EQ(n->size(), 1u);
    n = &(*n)[0];
  }
  EXPECT_EQ(n->as_string(), "x");
  EXPECT_YAML_ERROR(nested_sequences(kDepthLimit + 1), "test.yaml:1: nesting deeper than 64");

  const Node map = doc(nested_mappings(kDepthLimit));
  n = &map;
  for (int i = 0; i + 1 < kDepthLimit; ++i) n = &n->at("a");
  EXPECT_EQ(n->at("a").as_int(), 1);
  EXPECT_YAML_ERROR(nested_mappings(kDepthLimit + 1), "test.yaml:65: nesting deeper than 64");
  // Mixed: a mapping in each sequence item.
  std::string mixed;
  for (int i = 0; i <= kDepthLimit / 2; ++i) mixed += std::string(static_cast<std::size_t>(4 * i), ' ') + "- k:\n";
  EXPECT_YAML_ERROR(mixed, "nesting deeper than 64");
}

TEST(YamlLimits, DeepInputAtTheLimitCopiesNoTextPerLevel) {
  // 64 levels on one line ending in a 512 KiB scalar: the old parser copied the rest of the line at
  // every level (32 MiB here; 485 MB for 10000 levels). One line, one value: a few MiB at most.
  const std::string leaf(std::size_t{512} << 10, 'v');
  const ChildParse r = parse_in_child(nested_sequences(kDepthLimit, leaf));
  ASSERT_TRUE(r.exited);
  EXPECT_EQ(r.outcome, "ok");
  EXPECT_GT(r.peak_growth_kib, 0);  // the scalar itself is kept: the measure sees it
  EXPECT_LT(r.peak_growth_kib, 8 * 1024) << "peak growth " << r.peak_growth_kib << " KiB";
}

TEST(YamlLimits, InputOverTheSizeLimitIsRefused) {
  std::string big = "a: 1\n";
  while (big.size() <= kSizeLimit) big += "# padding padding padding padding padding padding padding\n";
  EXPECT_YAML_ERROR(big, "test.yaml: " + std::to_string(big.size()) + " bytes is too large");
  std::string at_limit = "a: 1\n";
  while (at_limit.size() + 1 < kSizeLimit) at_limit += '#';
  at_limit += '\n';
  ASSERT_EQ(at_limit.size(), kSizeLimit);
  EXPECT_EQ(doc(at_limit).at("a").as_int(), 1);

  const std::string path = (fs::path(::testing::TempDir()) / ("yaml_big_" + std::to_string(::getpid()) + ".yaml")).string();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fwrite(big.data(), 1, big.size(), f);
    std::fclose(f);
  }
  try {
    read_file(path);
    ADD_FAILURE() << "expected YamlError";
  } catch (const YamlError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": " + std::to_string(big.size()) + " bytes is too large"),
              std::string::npos)
        << e.what();
  }
  std::error_code ec;
  fs::remove(path, ec);
}

}  // namespace
