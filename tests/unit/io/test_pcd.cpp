// Tests for the PCD reader/writer: round trips, PCL's field layouts, the shared real files, errors.
#include "shared_data.h"
#include "stereonav/io/pcd.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <ostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "stereonav/io/lzf.h"

namespace stereonav::io {
// Lets gtest print encodings by name in parameterized test output.
void PrintTo(PcdEncoding e, std::ostream* os) { *os << to_string(e); }
}  // namespace stereonav::io

namespace {

namespace fs = std::filesystem;
using stereonav::cloud::CloudView;
using stereonav::cloud::PointCloud;
using stereonav::io::format_pcd;
using stereonav::io::kPcdMaxPoints;
using stereonav::io::lzf_compress;
using stereonav::io::lzf_compress_bound;
using stereonav::io::parse_pcd;
using stereonav::io::PcdEncoding;
using stereonav::io::PcdError;
using stereonav::io::PcdInfo;
using stereonav::io::read_pcd;
using stereonav::io::write_pcd;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

PcdInfo parse(const std::string& bytes, PointCloud& out) {
  return parse_pcd(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), out);
}

// The PcdError message parsing `bytes` gives, or "" when it parses.
std::string parse_error(const std::string& bytes) {
  PointCloud c;
  try {
    parse(bytes, c);
  } catch (const PcdError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_PARSE_ERROR(bytes, fragment)                                          \
  do {                                                                               \
    const std::string msg_ = parse_error(bytes);                                     \
    EXPECT_NE(msg_.find(fragment), std::string::npos) << "message: '" << msg_ << "'"; \
  } while (0)

// A unique file under the test temp dir, removed when the test ends.
class TempFile {
 public:
  explicit TempFile(const std::string& stem) {
    static int counter = 0;
    path_ = (fs::path(::testing::TempDir()) /
             (stem + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".pcd"))
                .string();
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

PointCloud make_cloud(std::size_t n, std::uint32_t width, std::uint32_t height, std::uint32_t seed,
                      bool with_nans) {
  PointCloud c(n);
  c.resize(n, width, height);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(-5.0f, 5.0f);
  for (std::size_t i = 0; i < n; ++i) {
    const bool hole = with_nans && (i % 5 == 1);
    c.x()[i] = hole ? kNaN : d(rng);
    c.y()[i] = hole ? kNaN : d(rng);
    c.z()[i] = hole ? kNaN : d(rng) * 1e-3f;  // small values check the text keeps full precision
  }
  return c;
}

// Same shape, and every coordinate equal (NaN matching NaN).
void expect_same_cloud(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.width(), b.width());
  EXPECT_EQ(a.height(), b.height());
  const float* pa[3] = {a.x(), a.y(), a.z()};
  const float* pb[3] = {b.x(), b.y(), b.z()};
  for (int k = 0; k < 3; ++k) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (std::isnan(pa[k][i])) {
        ASSERT_TRUE(std::isnan(pb[k][i])) << "axis " << k << " point " << i;
      } else {
        ASSERT_EQ(pa[k][i], pb[k][i]) << "axis " << k << " point " << i;
      }
    }
  }
}

std::size_t count_finite(const PointCloud& c) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (std::isfinite(c.x()[i]) && std::isfinite(c.y()[i]) && std::isfinite(c.z()[i])) ++n;
  }
  return n;
}

template <typename T>
void append(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

std::string compressed_payload(const std::string& raw) {
  std::string s;
  std::vector<std::uint8_t> c(lzf_compress_bound(raw.size()));
  const std::size_t n =
      lzf_compress(reinterpret_cast<const std::uint8_t*>(raw.data()), raw.size(), c.data(), c.size());
  append<std::uint32_t>(s, static_cast<std::uint32_t>(n));
  append<std::uint32_t>(s, static_cast<std::uint32_t>(raw.size()));
  s.append(reinterpret_cast<const char*>(c.data()), n);
  return s;
}

// ---- a generic file builder for PCL-style layouts with extra fields --------------------------

struct FieldSpec {
  std::string name;
  unsigned size;
  char type;
  unsigned count;
};

// Value of axis `a` (0..2) of point i, and of any other field's element: known, distinct numbers.
double axis_value(int a, std::size_t i) { return 0.25 * static_cast<double>(i) + 10.0 * a + 0.125; }

void append_value(std::string& s, const FieldSpec& f, double v) {
  if (f.type == 'F' && f.size == 4) append<float>(s, static_cast<float>(v));
  else if (f.type == 'F') append<double>(s, v);
  else for (unsigned b = 0; b < f.size; ++b) s += static_cast<char>(0xEE);
}

int axis_of(const FieldSpec& f) { return f.name == "x" ? 0 : f.name == "y" ? 1 : f.name == "z" ? 2 : -1; }

std::string header_for(const std::vector<FieldSpec>& fields, std::size_t n, const char* data) {
  std::string names, sizes, types, counts;
  for (const auto& f : fields) {
    names += " " + f.name;
    sizes += " " + std::to_string(f.size);
    types += std::string(" ") + f.type;
    counts += " " + std::to_string(f.count);
  }
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + names + "\nSIZE" + sizes +
         "\nTYPE" + types + "\nCOUNT" + counts + "\nWIDTH " + std::to_string(n) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA " + data + "\n";
}

// `padding_in_compressed`: PCL's own writer drops '_' fields from binary_compressed data.
std::string build_file(const std::vector<FieldSpec>& fields, std::size_t n, PcdEncoding enc,
                       bool padding_in_compressed = false) {
  std::string body;
  if (enc == PcdEncoding::kAscii) {
    for (std::size_t i = 0; i < n; ++i) {
      for (const auto& f : fields) {
        for (unsigned k = 0; k < f.count; ++k) {
          const int a = axis_of(f);
          char buf[64];
          std::snprintf(buf, sizeof(buf), "%.17g ", a >= 0 ? axis_value(a, i) : 7.0);
          body += buf;
        }
      }
      body += "\n";
    }
    return header_for(fields, n, "ascii") + body;
  }
  if (enc == PcdEncoding::kBinary) {
    for (std::size_t i = 0; i < n; ++i) {
      for (const auto& f : fields) {
        for (unsigned k = 0; k < f.count; ++k) append_value(body, f, axis_of(f) >= 0 ? axis_value(axis_of(f), i) : 7.0);
      }
    }
    return header_for(fields, n, "binary") + body;
  }
  for (const auto& f : fields) {
    if (f.name == "_" && !padding_in_compressed) continue;
    for (std::size_t i = 0; i < n; ++i) {
      for (unsigned k = 0; k < f.count; ++k) append_value(body, f, axis_of(f) >= 0 ? axis_value(axis_of(f), i) : 7.0);
    }
  }
  return header_for(fields, n, "binary_compressed") + compressed_payload(body);
}

void expect_axis_values(const PointCloud& c, std::size_t n) {
  ASSERT_EQ(c.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(c.x()[i], static_cast<float>(axis_value(0, i))) << i;
    ASSERT_EQ(c.y()[i], static_cast<float>(axis_value(1, i))) << i;
    ASSERT_EQ(c.z()[i], static_cast<float>(axis_value(2, i))) << i;
  }
}

const std::vector<FieldSpec> kXyzF4 = {{"x", 4, 'F', 1}, {"y", 4, 'F', 1}, {"z", 4, 'F', 1}};

// A small valid file in each encoding, for the truncation and corruption tests.
std::string small_file(PcdEncoding enc) { return build_file(kXyzF4, 40, enc); }

// ---- round trips -------------------------------------------------------------------------------

class PcdRoundTrip : public ::testing::TestWithParam<PcdEncoding> {};

TEST_P(PcdRoundTrip, OrganizedCloudWithNaNsKeepsShapeAndValues) {
  const PointCloud in = make_cloud(8 * 6, 8, 6, 1, true);
  TempFile f("organized");
  write_pcd(f.path(), in.view(), GetParam());
  PointCloud out;
  const PcdInfo info = read_pcd(f.path(), out);
  EXPECT_EQ(info.width, 8u);
  EXPECT_EQ(info.height, 6u);
  EXPECT_EQ(info.points, 48u);
  EXPECT_EQ(info.encoding, GetParam());
  EXPECT_EQ(info.fields, "x y z");
  EXPECT_EQ(info.version, "0.7");
  expect_same_cloud(in, out);
}

TEST_P(PcdRoundTrip, UnorganizedCloudRoundTripsExactly) {
  const PointCloud in = make_cloud(1000, 0, 1, 2, false);
  TempFile f("unorganized");
  write_pcd(f.path(), in.view(), GetParam());
  PointCloud out;
  const PcdInfo info = read_pcd(f.path(), out);
  EXPECT_EQ(info.width, 1000u);
  EXPECT_EQ(info.height, 1u);
  expect_same_cloud(in, out);
}

TEST_P(PcdRoundTrip, EmptyCloudRoundTrips) {
  PointCloud in(4);
  TempFile f("empty");
  write_pcd(f.path(), in.view(), GetParam());
  PointCloud out(10);
  const PcdInfo info = read_pcd(f.path(), out);
  EXPECT_EQ(info.points, 0u);
  EXPECT_EQ(info.width, 0u);
  EXPECT_EQ(info.height, 1u);
  EXPECT_EQ(out.size(), 0u);
}

TEST_P(PcdRoundTrip, FullSizeCameraFrameRoundTrips) {
  const PointCloud in = make_cloud(1280 * 720, 1280, 720, 3, true);
  PointCloud out;
  const std::string bytes = format_pcd(in.view(), GetParam());
  parse(bytes, out);
  expect_same_cloud(in, out);
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, PcdRoundTrip,
                         ::testing::Values(PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed),
                         [](const auto& p) { return std::string(stereonav::io::to_string(p.param)); });

TEST(PcdWrite, HeaderDeclaresXyzFloatsShapeAndIdentityViewpoint) {
  const PointCloud in = make_cloud(6, 3, 2, 4, false);
  const std::string s = format_pcd(in.view(), PcdEncoding::kBinary);
  const std::string expected_header =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
      "COUNT 1 1 1\nWIDTH 3\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 6\nDATA binary\n";
  ASSERT_EQ(s.substr(0, expected_header.size()), expected_header);
  EXPECT_EQ(s.size(), expected_header.size() + 6 * 12);  // packed x y z records, nothing more
}

TEST(PcdWrite, CompressedDataIsFieldByFieldAndSmallerForSmoothClouds) {
  PointCloud in(640 * 480);
  in.resize(640 * 480, 640, 480);
  for (std::size_t i = 0; i < in.size(); ++i) {
    in.x()[i] = 0.0f;
    in.y()[i] = 1.0f;
    in.z()[i] = 2.0f;
  }
  const std::string s = format_pcd(in.view(), PcdEncoding::kBinaryCompressed);
  const std::size_t data = s.find("DATA binary_compressed\n") + std::strlen("DATA binary_compressed\n");
  std::uint32_t comp = 0, raw = 0;
  std::memcpy(&comp, s.data() + data, 4);
  std::memcpy(&raw, s.data() + data + 4, 4);
  EXPECT_EQ(raw, 640u * 480u * 12u);
  EXPECT_EQ(s.size(), data + 8 + comp);
  EXPECT_LT(comp, raw / 50);

  std::vector<std::uint8_t> plain(raw);
  ASSERT_EQ(stereonav::io::lzf_decompress(reinterpret_cast<const std::uint8_t*>(s.data()) + data + 8, comp,
                                           plain.data(), plain.size()),
            raw);
  float first_y = 0, last_x = 0;
  std::memcpy(&last_x, plain.data() + 640 * 480 * 4 - 4, 4);  // end of the x block
  std::memcpy(&first_y, plain.data() + 640 * 480 * 4, 4);     // start of the y block
  EXPECT_EQ(last_x, 0.0f);
  EXPECT_EQ(first_y, 1.0f);
}

TEST(PcdWrite, RejectsViewWhoseShapeDoesNotMatchItsSize) {
  const PointCloud in = make_cloud(10, 0, 1, 5, false);
  CloudView v = in.view();
  v.width = 3;
  v.height = 3;
  EXPECT_THROW(format_pcd(v, PcdEncoding::kAscii), PcdError);
}

TEST(PcdWrite, UnwritablePathThrowsNamingThePath) {
  const PointCloud in = make_cloud(3, 0, 1, 6, false);
  const std::string path = "/nonexistent-dir-for-stereonav-test/out.pcd";
  try {
    write_pcd(path, in.view(), PcdEncoding::kBinary);
    FAIL() << "expected PcdError";
  } catch (const PcdError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

// ---- PCL layouts ---------------------------------------------------------------------------------

class PcdLayouts : public ::testing::TestWithParam<PcdEncoding> {};

TEST_P(PcdLayouts, ReadsDoublePrecisionXyzAsFloat) {
  const std::vector<FieldSpec> f8 = {{"x", 8, 'F', 1}, {"y", 8, 'F', 1}, {"z", 8, 'F', 1}};
  PointCloud c;
  parse(build_file(f8, 50, GetParam()), c);
  expect_axis_values(c, 50);
}

TEST_P(PcdLayouts, SkipsExtraFieldsPaddingAndMultiCountFields) {
  // Shaped like PCL's PointXYZRGBNormal plus a descriptor: xyz scattered among other fields.
  const std::vector<FieldSpec> fields = {
      {"normal_x", 4, 'F', 1}, {"x", 4, 'F', 1}, {"_", 1, 'U', 4},       {"rgb", 4, 'F', 1},
      {"y", 8, 'F', 1},        {"hist", 2, 'U', 5}, {"z", 4, 'F', 1}, {"curvature", 4, 'F', 1}};
  PointCloud c;
  const PcdInfo info = parse(build_file(fields, 33, GetParam()), c);
  EXPECT_EQ(info.fields, "normal_x x _ rgb y hist z curvature");
  expect_axis_values(c, 33);
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, PcdLayouts,
                         ::testing::Values(PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed),
                         [](const auto& p) { return std::string(stereonav::io::to_string(p.param)); });

TEST(PcdRead, CompressedDataThatKeepsPaddingFieldsIsAlsoAccepted) {
  const std::vector<FieldSpec> fields = {{"x", 4, 'F', 1}, {"_", 4, 'U', 1}, {"y", 4, 'F', 1}, {"z", 4, 'F', 1}};
  PointCloud c;
  parse(build_file(fields, 20, PcdEncoding::kBinaryCompressed, /*padding_in_compressed=*/true), c);
  expect_axis_values(c, 20);
}

TEST(PcdRead, AsciiLinesWithoutPaddingValuesAreAlsoAccepted) {
  const std::string s = "FIELDS x _ y z\nSIZE 4 4 4 4\nTYPE F U F F\nWIDTH 2\nDATA ascii\n1 2 3\n4 5 6\n";
  PointCloud c;
  parse(s, c);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.y()[1], 5.0f);
  EXPECT_EQ(c.z()[1], 6.0f);
  EXPECT_PARSE_ERROR("FIELDS x _ y z\nSIZE 4 4 4 4\nWIDTH 2\nDATA ascii\n1 2 3\n4 0 5 6\n",
                     "expected 3 values, found 4");
}

TEST(PcdRead, MissingCountLineMeansCountOne) {
  std::string body;
  for (int i = 0; i < 3; ++i) body += std::to_string(i) + " 1 2 99\n";
  const std::string s = "VERSION .7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 3\nHEIGHT 1\n"
                        "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n" + body;
  PointCloud c;
  const PcdInfo info = parse(s, c);
  EXPECT_EQ(info.version, ".7");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.x()[2], 2.0f);
  EXPECT_EQ(c.z()[2], 2.0f);
}

TEST(PcdRead, Version06HeaderWithoutViewpointIsRead) {
  const std::string s = "# .PCD v.6 - Point Cloud Data file format\nVERSION .6\nFIELDS x y z\nSIZE 4 4 4\n"
                        "TYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";
  PointCloud c;
  const PcdInfo info = parse(s, c);
  EXPECT_EQ(info.version, ".6");
  EXPECT_EQ(info.viewpoint[3], 1.0);  // identity default
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.z()[1], 6.0f);
}

TEST(PcdRead, CommentsBlankLinesAndCrlfLineEndingsAreTolerated) {
  const std::string s = "# a comment\r\nVERSION 0.7\r\n\r\n# another\r\nFIELDS x y z\r\nSIZE 4 4 4\r\nTYPE F F F\r\n"
                        "COUNT 1 1 1\r\nWIDTH 2\r\nHEIGHT 1\r\nVIEWPOINT 1 2 3 1 0 0 0\r\nPOINTS 2\r\n"
                        "DATA ascii\r\n1 2 3\r\n\r\n4 5 6\r\n";
  PointCloud c;
  const PcdInfo info = parse(s, c);
  EXPECT_EQ(info.viewpoint[1], 2.0);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.x()[1], 4.0f);
}

TEST(PcdRead, AsciiAcceptsNanSpellingsSignsAndExponents) {
  const std::string s = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 2\n"
                        "POINTS 4\nDATA ascii\nnan nan nan\nNaN -nan NAN\n+1.5 -2 1e-3\n\t3  4\t5   \n";
  PointCloud c;
  parse(s, c);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.width(), 2u);
  EXPECT_EQ(c.height(), 2u);
  EXPECT_TRUE(std::isnan(c.x()[0]) && std::isnan(c.y()[1]) && std::isnan(c.z()[1]));
  EXPECT_EQ(c.x()[2], 1.5f);
  EXPECT_EQ(c.y()[2], -2.0f);
  EXPECT_EQ(c.z()[2], 1e-3f);
  EXPECT_EQ(c.z()[3], 5.0f);
}

TEST(PcdRead, PointsAndWidthEachDefaultFromTheOther) {
  PointCloud c;
  const PcdInfo a = parse("FIELDS x y z\nSIZE 4 4 4\nWIDTH 2\nHEIGHT 1\nDATA ascii\n1 2 3\n4 5 6\n", c);
  EXPECT_EQ(a.points, 2u);
  const PcdInfo b = parse("FIELDS x y z\nSIZE 4 4 4\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n", c);
  EXPECT_EQ(b.width, 2u);
  EXPECT_EQ(b.height, 1u);
}

TEST(PcdRead, TrailingBytesAfterBinaryDataAreIgnored) {
  PointCloud c;
  parse(small_file(PcdEncoding::kBinary) + std::string(100, '\0'), c);
  expect_axis_values(c, 40);
}

TEST(PcdRead, ReadingReplacesPreviousContentsOfTheCloud) {
  PointCloud c = make_cloud(500, 0, 1, 7, false);
  parse(small_file(PcdEncoding::kBinaryCompressed), c);
  expect_axis_values(c, 40);
  EXPECT_EQ(c.width(), 40u);
}

// ---- real PCL files ------------------------------------------------------------------------------

std::string shared_pcl(const char* name) { return stereonav::test::shared_data(std::string("pcl/") + name); }

// Skipped without ../shared/data, failed under CI (tests/support/shared_data.h).
#define SKIP_WITHOUT_SHARED_DATA() STEREONAV_REQUIRE_SHARED_DATA(stereonav::test::shared_data("pcl"))

TEST(PcdSharedFiles, StereoTableSceneHasExpectedShapeAndValidPointCount) {
  SKIP_WITHOUT_SHARED_DATA();
  PointCloud c;
  const auto t0 = std::chrono::steady_clock::now();
  const PcdInfo info = read_pcd(shared_pcl("table_scene_mug_stereo_textured.pcd"), c);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("read_ms", std::to_string(ms));
  EXPECT_EQ(info.encoding, PcdEncoding::kBinaryCompressed);
  EXPECT_EQ(info.fields, "x y z rgba");
  EXPECT_EQ(info.width, 640u);
  EXPECT_EQ(info.height, 480u);
  EXPECT_EQ(c.width(), 640u);
  EXPECT_EQ(c.height(), 480u);
  ASSERT_EQ(c.size(), 307200u);
  EXPECT_EQ(count_finite(c), 209280u);
  // A camera looking at a table: every valid depth is in front of it and within a few metres.
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (std::isfinite(c.z()[i])) {
      ASSERT_GT(c.z()[i], 0.0f);
      ASSERT_LT(c.z()[i], 10.0f);
    }
  }
}

TEST(PcdSharedFiles, MilkCartonSceneHasExpectedValidPointCount) {
  SKIP_WITHOUT_SHARED_DATA();
  PointCloud c;
  const PcdInfo info = read_pcd(shared_pcl("milk_cartoon_all_small_clorox.pcd"), c);
  EXPECT_EQ(info.width, 640u);
  EXPECT_EQ(info.height, 480u);
  EXPECT_EQ(count_finite(c), 241407u);
}

TEST(PcdSharedFiles, DepthSequenceFrameReadsAsOrganized640x480) {
  SKIP_WITHOUT_SHARED_DATA();
  PointCloud c;
  const PcdInfo info = read_pcd(shared_pcl("frame_20121214T142255.814212.pcd"), c);
  EXPECT_EQ(info.width, 640u);
  EXPECT_EQ(info.height, 480u);
  EXPECT_EQ(info.viewpoint[4], 1.0);  // this file's VIEWPOINT is 0 0 0 0 1 0 0
  const std::size_t finite = count_finite(c);
  EXPECT_GT(finite, 100000u);
  EXPECT_LT(finite, 307200u);
}

TEST(PcdSharedFiles, RealFileSurvivesRewriteInEveryEncoding) {
  SKIP_WITHOUT_SHARED_DATA();
  PointCloud in;
  read_pcd(shared_pcl("table_scene_mug_stereo_textured.pcd"), in);
  for (PcdEncoding enc : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    PointCloud out;
    parse(format_pcd(in.view(), enc), out);
    expect_same_cloud(in, out);
  }
}

TEST(PcdSharedFiles, ImageOnlyFileIsRejectedForLackingXyz) {
  SKIP_WITHOUT_SHARED_DATA();
  PointCloud c;
  try {
    read_pcd(shared_pcl("stereo_left.pcd"), c);
    FAIL() << "expected PcdError";
  } catch (const PcdError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("stereo_left.pcd"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no 'x' field"), std::string::npos) << msg;
  }
}

// ---- errors --------------------------------------------------------------------------------------

const std::string kAsciiHead =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n";

TEST(PcdErrors, MissingFileIsReportedWithItsPath) {
  PointCloud c;
  try {
    read_pcd("/no/such/file.pcd", c);
    FAIL() << "expected PcdError";
  } catch (const PcdError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/file.pcd"), std::string::npos) << e.what();
  }
}

TEST(PcdErrors, ErrorsFromFilesNameTheFile) {
  TempFile f("bad");
  {
    std::FILE* fp = std::fopen(f.path().c_str(), "wb");
    ASSERT_NE(fp, nullptr);
    std::fputs("FIELDS y z\nSIZE 4 4\nWIDTH 1\nDATA ascii\n1 2\n", fp);
    std::fclose(fp);
  }
  PointCloud c;
  try {
    read_pcd(f.path(), c);
    FAIL() << "expected PcdError";
  } catch (const PcdError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(f.path() + ": ", 0), 0u) << e.what();
  }
}

TEST(PcdErrors, EmptyOrNonPcdInputHasNoDataLine) {
  EXPECT_PARSE_ERROR("", "no DATA line");
  EXPECT_PARSE_ERROR("# only a comment\n", "no DATA line");
  EXPECT_PARSE_ERROR(kAsciiHead, "no DATA line");
}

TEST(PcdErrors, MissingXyzFieldIsNamed) {
  EXPECT_PARSE_ERROR("FIELDS x y rgb\nSIZE 4 4 4\nWIDTH 1\nDATA ascii\n1 2 3\n", "no 'z' field");
  EXPECT_PARSE_ERROR("FIELDS y z\nSIZE 4 4\nWIDTH 1\nDATA ascii\n1 2\n", "no 'x' field");
}

TEST(PcdErrors, XyzMustBeSingleFloats) {
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nTYPE U F F\nWIDTH 1\nDATA ascii\n1 2 3\n", "field 'x' must be TYPE F");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nCOUNT 1 2 1\nWIDTH 1\nDATA ascii\n1 2 3 4\n",
                     "field 'y' must be TYPE F");
  EXPECT_PARSE_ERROR("FIELDS x y z x\nSIZE 4 4 4 4\nWIDTH 1\nDATA ascii\n1 2 3 4\n", "appears twice");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 2\nWIDTH 1\nDATA ascii\n1 2 3\n", "SIZE 2");
}

TEST(PcdErrors, UnknownDataTypeIsRejected) {
  EXPECT_PARSE_ERROR(kAsciiHead + "DATA binary_lz4\n", "unknown DATA type 'binary_lz4'");
}

TEST(PcdErrors, PointsNotWidthTimesHeightIsRejected) {
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nWIDTH 4\nHEIGHT 3\nPOINTS 11\nDATA ascii\n",
                     "POINTS 11 != WIDTH * HEIGHT");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nWIDTH 4\nHEIGHT 0\nPOINTS 0\nDATA ascii\n", "HEIGHT is 0");
}

TEST(PcdErrors, MismatchedListLengthsAreRejected) {
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4\nWIDTH 1\nDATA ascii\n1 2 3\n", "SIZE lists 2 values but FIELDS lists 3");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F F\nWIDTH 1\nDATA ascii\n1 2 3\n", "TYPE lists 4 values");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nCOUNT 1 1\nWIDTH 1\nDATA ascii\n1 2 3\n", "COUNT lists 2 values");
  EXPECT_PARSE_ERROR("FIELDS x y z\nWIDTH 1\nDATA ascii\n1 2 3\n", "no SIZE line");
}

TEST(PcdErrors, MalformedHeaderValuesAreRejected) {
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nWIDTH -3\nDATA ascii\n", "bad WIDTH value '-3'");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nWIDTH 2x\nDATA ascii\n", "bad WIDTH value");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nWIDTH 1\nDATA ascii\n", "bad TYPE value 'Q'");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nCOUNT 1 1 0\nWIDTH 1\nDATA ascii\n", "bad COUNT value '0'");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 3\nWIDTH 1\nDATA ascii\n", "bad SIZE value '3'");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nWIDTH 1\nVIEWPOINT 0 0 0 1\nDATA ascii\n", "VIEWPOINT needs 7 values");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nWIDTH 1\nWIDTH 1\nDATA ascii\n", "WIDTH appears twice");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nWIDHT 1\nDATA ascii\n", "unknown header key 'WIDHT'");
  EXPECT_PARSE_ERROR("VERSION 2.0\nFIELDS x y z\nSIZE 4 4 4\nWIDTH 1\nDATA ascii\n", "unsupported VERSION");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nHEIGHT 1\nDATA ascii\n", "neither WIDTH nor POINTS");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nWIDTH 99999999999\nDATA ascii\n", "too large");
}

TEST(PcdErrors, AbsurdPointCountIsRefusedBeforeAllocating) {
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nWIDTH 200000000\nHEIGHT 1\nDATA binary\n",
                     "exceeds the reader's limit");
  // Within the limit but far more than the file holds: must fail on the size check, not on memory.
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nWIDTH 90000000\nHEIGHT 1\nDATA binary\n\x01\x02", "truncated");
  EXPECT_PARSE_ERROR("FIELDS x y z\nSIZE 4 4 4\nWIDTH 90000000\nHEIGHT 1\nDATA ascii\n1 2 3\n", "truncated");
  std::string comp = "FIELDS x y z\nSIZE 4 4 4\nWIDTH 90000000\nHEIGHT 1\nDATA binary_compressed\n";
  append<std::uint32_t>(comp, 4);
  append<std::uint32_t>(comp, 90000000u * 12u);
  comp += std::string(4, '\0');
  EXPECT_PARSE_ERROR(comp, "cannot hold");
  std::string huge_count = "FIELDS x y z h\nSIZE 4 4 4 8\nCOUNT 1 1 1 1000000\nWIDTH 100\nDATA binary\n";
  EXPECT_PARSE_ERROR(huge_count, "truncated");
  EXPECT_PARSE_ERROR("FIELDS x y z h\nSIZE 4 4 4 8\nCOUNT 1 1 1 99999999\nWIDTH 1\nDATA binary\n", "bad COUNT value");
}

TEST(PcdErrors, TruncatedBinaryDataIsReported) {
  const std::string full = small_file(PcdEncoding::kBinary);
  EXPECT_PARSE_ERROR(full.substr(0, full.size() - 1), "truncated");
}

TEST(PcdErrors, TruncatedCompressedDataIsReported) {
  const std::string full = small_file(PcdEncoding::kBinaryCompressed);
  const std::size_t data = full.find("binary_compressed\n") + std::strlen("binary_compressed\n");
  EXPECT_PARSE_ERROR(full.substr(0, data + 5), "lacks its 8-byte size header");
  EXPECT_PARSE_ERROR(full.substr(0, full.size() - 1), "truncated: compressed size");
}

TEST(PcdErrors, TruncatedAsciiDataIsReported) {
  EXPECT_PARSE_ERROR(kAsciiHead + "DATA ascii\n1 2 3\n", "truncated");
  EXPECT_PARSE_ERROR(kAsciiHead + "DATA ascii\n10 20 30\n40 50\n", "expected 3 values, found 2");
}

TEST(PcdErrors, ExtraAsciiLinesAreReported) {
  EXPECT_PARSE_ERROR(kAsciiHead + "DATA ascii\n1 2 3\n4 5 6\n7 8 9\n", "more ascii data than POINTS");
}

TEST(PcdErrors, BadAsciiNumbersAreReportedWithTheirLine) {
  EXPECT_PARSE_ERROR(kAsciiHead + "DATA ascii\n1 2 3\n4 five 6\n", "line 11: bad number 'five'");
  EXPECT_PARSE_ERROR(kAsciiHead + "DATA ascii\n1 2 3\n4 5 6.0.1\n", "bad number '6.0.1'");
  EXPECT_PARSE_ERROR(kAsciiHead + "DATA ascii\n1 2 3\n4 5 1e99\n", "bad number '1e99'");  // not a float
  EXPECT_PARSE_ERROR("FIELDS x y z rgb\nSIZE 4 4 4 4\nWIDTH 1\nDATA ascii\n1 2 3 red\n", "bad number 'red'");
}

TEST(PcdErrors, UncompressedSizeMismatchIsReported) {
  std::string raw(40 * 12 - 4, '\0');  // one float short of 40 points x 12 bytes
  const std::string file = header_for(kXyzF4, 40, "binary_compressed") + compressed_payload(raw);
  EXPECT_PARSE_ERROR(file, "uncompressed size mismatch: file says 476 bytes, header implies 480");
}

TEST(PcdErrors, LzfDataDecompressingShortOfItsDeclaredSizeIsReported) {
  // A valid stream for 40 bytes whose size header claims 480: LZF and header disagree.
  const std::string raw = "abcdefghijklmnopqrstuvwxyz0123456789ABCD";  // incompressible
  std::string payload = compressed_payload(raw);
  const std::uint32_t claimed = 480;
  std::memcpy(&payload[4], &claimed, 4);
  EXPECT_PARSE_ERROR(header_for(kXyzF4, 40, "binary_compressed") + payload, "decompressed to 40 bytes");
}

TEST(PcdErrors, CorruptLzfStreamIsReported) {
  std::string file = header_for(kXyzF4, 40, "binary_compressed");
  append<std::uint32_t>(file, 8);
  append<std::uint32_t>(file, 480);
  // A back reference as the first token points before the start of the output.
  file += std::string("\x20\x10\x20\x10\x20\x10\x20\x10", 8);
  EXPECT_PARSE_ERROR(file, "corrupt LZF data");
}

TEST(PcdErrors, EveryTruncationOfAValidFileFailsCleanly) {
  // Cutting a file anywhere must give a PcdError or (for cuts in trailing text) a valid cloud,
  // never a crash or an out-of-bounds read (the sanitizer build checks the latter).
  for (PcdEncoding enc : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const std::string full = small_file(enc);
    for (std::size_t len = 0; len < full.size(); ++len) {
      PointCloud c;
      try {
        parse(full.substr(0, len), c);
        EXPECT_EQ(c.size(), 40u);  // only possible when the cut removed nothing that mattered
      } catch (const PcdError&) {
      }
    }
  }
}

TEST(PcdErrors, RandomByteCorruptionFailsCleanly) {
  std::mt19937 rng(21);
  for (PcdEncoding enc : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const std::string full = small_file(enc);
    for (int trial = 0; trial < 1500; ++trial) {
      std::string bad = full;
      for (int k = 0; k < 3; ++k) bad[rng() % bad.size()] = static_cast<char>(rng());
      PointCloud c;
      try {
        parse(bad, c);
        EXPECT_LE(c.size(), 40u);
      } catch (const PcdError&) {
      }
    }
  }
}

}  // namespace
