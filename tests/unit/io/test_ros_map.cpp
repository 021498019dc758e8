// Tests for ROS map_server maps: the real nav2 map, row order, save -> load round trips, negate,
// scale and raw modes, PNG map images, the PGM reader, and every refusal with its message.
#include "shared_data.h"
#include "stereonav/io/ros_map.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "stereonav/io/pgm.h"
#include "stereonav/io/png.h"

namespace {

namespace fs = std::filesystem;
using stereonav::io::format_pgm;
using stereonav::io::kPgmMaxSide;
using stereonav::io::load_ros_map;
using stereonav::io::parse_pgm;
using stereonav::io::PgmError;
using stereonav::io::PgmImage;
using stereonav::io::read_pgm;
using stereonav::io::read_ros_map_yaml;
using stereonav::io::RosMapError;
using stereonav::io::RosMapMeta;
using stereonav::io::RosMapSaveOptions;
using stereonav::io::save_ros_map;
using stereonav::io::write_png;
using stereonav::map::CellState;
using stereonav::map::GridGeometry;
using stereonav::map::StateGrid;

constexpr CellState kFree = CellState::kFree;
constexpr CellState kOcc = CellState::kOccupied;
constexpr CellState kUnk = CellState::kUnknown;

// A fresh directory under the test temp dir, removed with everything in it when the test ends.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = fs::path(::testing::TempDir()) /
            ("ros_map_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A P5 file with maxval 255 built here (not with the code under test).
std::string p5(int w, int h, const std::vector<std::uint8_t>& px) {
  return "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n" + std::string(px.begin(), px.end());
}

// The usual YAML for `image`, with `extra` lines appended (later keys are not overridden: give
// `skip` to leave one of the defaults out).
std::string map_yaml(const std::string& image, const std::string& extra = "", const std::string& skip = "") {
  std::string y;
  const std::pair<const char*, std::string> keys[] = {{"image", image},
                                                       {"resolution", "0.1"},
                                                       {"origin", "[1.0, 2.0, 0.0]"},
                                                       {"negate", "0"},
                                                       {"occupied_thresh", "0.65"},
                                                       {"free_thresh", "0.196"}};
  for (const auto& kv : keys) {
    if (skip != kv.first && ("\n" + extra).find("\n" + std::string(kv.first) + ":") == std::string::npos) {
      y += std::string(kv.first) + ": " + kv.second + "\n";
    }
  }
  return y + extra;
}

// Writes `image_bytes` as <dir>/<image_name> and a YAML for it; returns the YAML's path.
std::string make_map(const TempDir& dir, const std::string& image_name, const std::string& image_bytes,
                     const std::string& extra = "") {
  write_file(dir.file(image_name), image_bytes);
  const std::string yaml = dir.file("map.yaml");
  write_file(yaml, map_yaml(image_name, extra));
  return yaml;
}

std::string load_error(const std::string& yaml) {
  StateGrid g;
  try {
    load_ros_map(yaml, &g);
  } catch (const RosMapError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_LOAD_ERROR(yaml, fragment)                                              \
  do {                                                                                 \
    const std::string msg_ = load_error(yaml);                                         \
    EXPECT_NE(msg_.find(fragment), std::string::npos) << "message: '" << msg_ << "'"; \
  } while (0)

// The loaded grid as image rows (row 0 = top), for comparing with pixel classes.
std::vector<CellState> top_down(const StateGrid& g) {
  std::vector<CellState> v;
  for (int y = 0; y < g.height(); ++y) {
    for (int x = 0; x < g.width(); ++x) v.push_back(g.at(x, g.height() - 1 - y));
  }
  return v;
}

void expect_same_grid(const StateGrid& a, const StateGrid& b) {
  const GridGeometry &ga = a.geometry(), &gb = b.geometry();
  ASSERT_EQ(ga.width, gb.width);
  ASSERT_EQ(ga.height, gb.height);
  EXPECT_EQ(ga.resolution_m, gb.resolution_m);
  EXPECT_EQ(ga.origin_x_m, gb.origin_x_m);
  EXPECT_EQ(ga.origin_y_m, gb.origin_y_m);
  EXPECT_EQ(ga.origin_yaw_rad, gb.origin_yaw_rad);
  for (int j = 0; j < ga.height; ++j) {
    for (int i = 0; i < ga.width; ++i) ASSERT_EQ(a.at(i, j), b.at(i, j)) << "cell " << i << "," << j;
  }
}

// ---- the real nav2 map ---------------------------------------------------------------------------

std::string shared_map(const char* name) { return stereonav::test::shared_data(std::string("maps/") + name); }

// Skipped without ../shared/data, failed under CI (tests/support/shared_data.h).
#define SKIP_WITHOUT_SHARED_MAP() STEREONAV_REQUIRE_SHARED_DATA(shared_map("tb3_sandbox.yaml"))

// The tb3 image's pixels read straight from the file: an 8-bit P5 ends with its raster.
std::vector<std::uint8_t> tb3_pixels() {
  const std::string bytes = read_file(shared_map("tb3_sandbox.pgm"));
  const std::size_t n = 384u * 384u;
  if (bytes.size() < n) return {};
  return std::vector<std::uint8_t>(bytes.end() - static_cast<std::ptrdiff_t>(n), bytes.end());
}

// nav2's saved trinary values: 0 occupied, 254 free, 205 unknown.
CellState saved_class(std::uint8_t v) { return v == 0 ? kOcc : v == 254 ? kFree : kUnk; }

TEST(RosMapTb3, LoadsWithTheYamlsGeometry) {
  SKIP_WITHOUT_SHARED_MAP();
  StateGrid g;
  RosMapMeta m;
  const auto t0 = std::chrono::steady_clock::now();
  load_ros_map(shared_map("tb3_sandbox.yaml"), &g, &m);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("load_ms", std::to_string(ms));
  EXPECT_EQ(g.width(), 384);
  EXPECT_EQ(g.height(), 384);
  EXPECT_EQ(g.size(), 384u * 384u);
  EXPECT_EQ(g.geometry().resolution_m, 0.05f);
  EXPECT_EQ(g.geometry().origin_x_m, -10.0f);
  EXPECT_EQ(g.geometry().origin_y_m, -10.0f);
  EXPECT_EQ(g.geometry().origin_yaw_rad, 0.0f);
  EXPECT_EQ(m.image, "tb3_sandbox.pgm");
  EXPECT_EQ(fs::path(m.image_path), fs::path(shared_map("tb3_sandbox.pgm")));
  EXPECT_EQ(m.mode, RosMapMeta::Mode::kTrinary);
  EXPECT_FALSE(m.negate);
  EXPECT_EQ(m.occupied_thresh, 0.65);
  EXPECT_EQ(m.free_thresh, 0.196);
}

TEST(RosMapTb3, EveryCellMatchesItsPixelWithRowsFlipped) {
  SKIP_WITHOUT_SHARED_MAP();
  const std::vector<std::uint8_t> px = tb3_pixels();
  ASSERT_EQ(px.size(), 384u * 384u);
  std::size_t want[3] = {0, 0, 0};
  for (const std::uint8_t v : px) {
    ASSERT_TRUE(v == 0 || v == 254 || v == 205) << "unexpected pixel value " << int(v);
    ++want[static_cast<int>(saved_class(v))];
  }
  StateGrid g;
  load_ros_map(shared_map("tb3_sandbox.yaml"), &g);
  std::size_t got[3] = {0, 0, 0};
  for (std::size_t k = 0; k < g.size(); ++k) ++got[static_cast<int>(g[k])];
  EXPECT_EQ(got[0], want[0]);  // free
  EXPECT_EQ(got[1], want[1]);  // occupied
  EXPECT_EQ(got[2], want[2]);  // unknown
  RecordProperty("free_cells", std::to_string(got[0]));
  RecordProperty("occupied_cells", std::to_string(got[1]));
  RecordProperty("unknown_cells", std::to_string(got[2]));
  // A real map: walls, some mapped floor, and unknown around it.
  EXPECT_GT(got[1], 100u);
  EXPECT_GT(got[0], got[1]);
  EXPECT_GT(got[2], got[0]);
  const std::vector<CellState> cells = top_down(g);
  for (std::size_t k = 0; k < px.size(); ++k) ASSERT_EQ(cells[k], saved_class(px[k])) << "pixel " << k;
}

TEST(RosMapTb3, SaveThenLoadGivesTheSameMap) {
  SKIP_WITHOUT_SHARED_MAP();
  TempDir dir;
  StateGrid a, b;
  RosMapMeta m;
  load_ros_map(shared_map("tb3_sandbox.yaml"), &a, &m);
  RosMapSaveOptions opt;
  opt.occupied_thresh = m.occupied_thresh;
  opt.free_thresh = m.free_thresh;
  save_ros_map(dir.file("tb3.yaml"), a, opt);
  load_ros_map(dir.file("tb3.yaml"), &b);
  expect_same_grid(a, b);
  // Same pixels as nav2 wrote them.
  const PgmImage img = read_pgm(dir.file("tb3.pgm"));
  const std::vector<std::uint8_t> px = tb3_pixels();
  ASSERT_EQ(img.pixels.size(), px.size());
  for (std::size_t k = 0; k < px.size(); ++k) ASSERT_EQ(img.pixels[k], px[k]) << "pixel " << k;
}

TEST(RosMapTb3, PngCopyOfTheImageLoadsLikeThePgm) {
  SKIP_WITHOUT_SHARED_MAP();
  TempDir dir;
  const std::vector<std::uint8_t> px = tb3_pixels();
  ASSERT_EQ(px.size(), 384u * 384u);
  std::vector<std::uint8_t> rgb;
  for (const std::uint8_t v : px) rgb.insert(rgb.end(), {v, v, v});
  write_png(dir.file("gray.png"), 384, 384, 1, px.data());
  write_png(dir.file("rgb.png"), 384, 384, 3, rgb.data());
  StateGrid from_pgm;
  load_ros_map(shared_map("tb3_sandbox.yaml"), &from_pgm);
  const std::string yaml_text = read_file(shared_map("tb3_sandbox.yaml"));
  for (const char* name : {"gray.png", "rgb.png"}) {
    std::string y = yaml_text;
    y.replace(y.find("tb3_sandbox.pgm"), 15, name);
    write_file(dir.file("png.yaml"), y);
    StateGrid from_png;
    load_ros_map(dir.file("png.yaml"), &from_png);
    SCOPED_TRACE(name);
    expect_same_grid(from_pgm, from_png);
  }
}

// ---- row order and geometry ----------------------------------------------------------------------

TEST(RosMapLoad, ImageRowZeroIsTheGridsTopRow) {
  TempDir dir;
  const int w = 4, h = 3;
  std::vector<std::uint8_t> px(w * h, 254);
  px[1] = 0;  // image row 0 (top), column 1
  const std::string yaml = make_map(dir, "m.pgm", p5(w, h, px));
  StateGrid g;
  load_ros_map(yaml, &g);
  ASSERT_EQ(g.width(), 4);
  ASSERT_EQ(g.height(), 3);
  EXPECT_EQ(g.at(1, 2), kOcc);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      if (i != 1 || j != 2) {
        EXPECT_EQ(g.at(i, j), kFree) << i << "," << j;
      }
    }
  }
  // The pixel's centre in the map frame, from the YAML alone: origin (1, 2) is the lower-left
  // corner of the bottom image row, 0.1 m cells, so image row 0 spans y in [2.2, 2.3).
  int i = -1, j = -1;
  ASSERT_TRUE(g.geometry().world_to_cell(1.0f + 1.5f * 0.1f, 2.0f + 2.5f * 0.1f, &i, &j));
  EXPECT_EQ(i, 1);
  EXPECT_EQ(j, 2);
  EXPECT_EQ(g.at(i, j), kOcc);
}

TEST(RosMapLoad, RotatedOriginIsKeptAndUsedByWorldToCell) {
  TempDir dir;
  std::vector<std::uint8_t> px(3 * 2, 254);
  px[0] = 0;  // top-left pixel
  const std::string yaml = make_map(dir, "m.pgm", p5(3, 2, px), "origin: [0.5, -1, 1.5707963267948966]\n");
  StateGrid g;
  load_ros_map(yaml, &g);
  EXPECT_FLOAT_EQ(g.geometry().origin_yaw_rad, 1.5707963f);
  // Grid +x points along map +y, grid +y along map -x: cell (0, 1)'s centre is at
  // (0.5 - 1.5 * 0.1, -1 + 0.5 * 0.1).
  int i = -1, j = -1;
  ASSERT_TRUE(g.geometry().world_to_cell(0.5f - 0.15f, -1.0f + 0.05f, &i, &j));
  EXPECT_EQ(i, 0);
  EXPECT_EQ(j, 1);
  EXPECT_EQ(g.at(i, j), kOcc);
}

TEST(RosMapLoad, ThresholdsApplyToPEqualsOneMinusValueOver255) {
  TempDir dir;
  // p = (255 - v) / 255: 89 -> 0.651 (> 0.65), 90 -> 0.647, 204 -> 0.2, 206 -> 0.192 (< 0.196).
  const std::string yaml = make_map(dir, "m.pgm", p5(6, 1, {0, 89, 90, 204, 206, 255}));
  StateGrid g;
  load_ros_map(yaml, &g);
  EXPECT_EQ(top_down(g), (std::vector<CellState>{kOcc, kOcc, kUnk, kUnk, kFree, kFree}));
}

TEST(RosMapLoad, ThresholdsAreStrictComparisons) {
  TempDir dir;
  // p of 0 is exactly 1.0 and of 255 exactly 0.0: with thresholds at those values neither passes.
  const std::string yaml =
      make_map(dir, "m.pgm", p5(3, 1, {0, 128, 255}), "occupied_thresh: 1.0\nfree_thresh: 0.0\n");
  StateGrid g;
  load_ros_map(yaml, &g);
  EXPECT_EQ(top_down(g), (std::vector<CellState>{kUnk, kUnk, kUnk}));
}

TEST(RosMapLoad, NegateSwapsWhiteAndBlack) {
  TempDir dir;
  // negate: p = v / 255: 0 -> 0 free, 254 -> 0.996 occupied, 205 -> 0.804 occupied, 40 -> 0.157 free,
  // 100 -> 0.392 unknown.
  const std::string yaml = make_map(dir, "m.pgm", p5(5, 1, {0, 254, 205, 40, 100}), "negate: 1\n");
  StateGrid g;
  RosMapMeta m;
  load_ros_map(yaml, &g, &m);
  EXPECT_TRUE(m.negate);
  EXPECT_EQ(top_down(g), (std::vector<CellState>{kFree, kOcc, kOcc, kFree, kUnk}));
}

TEST(RosMapLoad, NegateAcceptsBooleansAsNav2Does) {
  TempDir dir;
  const std::string yaml = make_map(dir, "m.pgm", p5(1, 1, {0}), "negate: true\n");
  StateGrid g;
  load_ros_map(yaml, &g);
  EXPECT_EQ(g.at(0, 0), kFree);
}

TEST(RosMapLoad, ImagePathIsRelativeToTheYamlsDirectoryUnlessAbsolute) {
  TempDir dir;
  fs::create_directories(dir.file("maps/img"));
  write_file(dir.file("maps/img/m.pgm"), p5(1, 1, {0}));
  write_file(dir.file("maps/rel.yaml"), map_yaml("img/m.pgm"));
  write_file(dir.file("abs.yaml"), map_yaml(fs::absolute(dir.file("maps/img/m.pgm")).string()));
  for (const char* y : {"maps/rel.yaml", "abs.yaml"}) {
    StateGrid g;
    RosMapMeta m;
    load_ros_map(dir.file(y), &g, &m);
    EXPECT_EQ(g.at(0, 0), kOcc) << y;
    EXPECT_TRUE(fs::equivalent(m.image_path, dir.file("maps/img/m.pgm"))) << m.image_path;
  }
}

TEST(RosMapLoad, LoadingReplacesAPreviouslySizedGrid) {
  TempDir dir;
  StateGrid g(GridGeometry{50, 60, 0.2f, 0, 0, 0});
  g.fill(kOcc);
  load_ros_map(make_map(dir, "m.pgm", p5(2, 1, {254, 254})), &g);
  EXPECT_EQ(g.width(), 2);
  EXPECT_EQ(g.height(), 1);
  EXPECT_EQ(g.size(), 2u);
  EXPECT_EQ(g.at(0, 0), kFree);
  EXPECT_EQ(g.at(1, 0), kFree);
}

TEST(RosMapLoad, UnknownKeysAndCommentsAreIgnored) {
  TempDir dir;
  const std::string yaml =
      make_map(dir, "m.pgm", p5(1, 1, {0}), "# saved by hand\nelevation_image: e.pgm\nextra:\n  nested: 1\n");
  StateGrid g;
  load_ros_map(yaml, &g);
  EXPECT_EQ(g.at(0, 0), kOcc);
}

// ---- modes ---------------------------------------------------------------------------------------

TEST(RosMapModes, ModeKeyIsParsedAndDefaultsToTrinary) {
  TempDir dir;
  write_file(dir.file("m.pgm"), p5(1, 1, {0}));
  for (const char* mode : {"trinary", "scale", "raw"}) {
    write_file(dir.file("m.yaml"), map_yaml("m.pgm", std::string("mode: ") + mode + "\n"));
    EXPECT_STREQ(to_string(read_ros_map_yaml(dir.file("m.yaml")).mode), mode);
  }
  write_file(dir.file("m.yaml"), map_yaml("m.pgm"));
  EXPECT_EQ(read_ros_map_yaml(dir.file("m.yaml")).mode, RosMapMeta::Mode::kTrinary);
}

TEST(RosMapModes, ScaleModeThresholdsOpaquePixelsAndMakesTranslucentOnesUnknown) {
  TempDir dir;
  // RGBA: black opaque, white opaque, mid gray opaque, black with alpha 254, white with alpha 0,
  // gray 60 opaque (p 0.765 from the colours alone; 0.574 if alpha were averaged in).
  const std::vector<std::uint8_t> px = {0, 0, 0, 255, 255, 255, 255, 255, 128, 128, 128, 255,
                                        0, 0, 0, 254, 255, 255, 255, 0,   60,  60,  60,  255};
  write_png(dir.file("m.png"), 6, 1, 4, px.data());
  write_file(dir.file("m.yaml"), map_yaml("m.png", "mode: scale\n"));
  StateGrid g;
  load_ros_map(dir.file("m.yaml"), &g);
  EXPECT_EQ(top_down(g), (std::vector<CellState>{kOcc, kFree, kUnk, kUnk, kUnk, kOcc}));
}

TEST(RosMapModes, TrinaryModeAveragesAlphaWithTheColours) {
  TempDir dir;
  // nav2 averages alpha in trinary mode: white with alpha 0 -> shade 0.75, p 0.25 (unknown); black
  // with alpha 255 -> shade 0.25, p 0.75 (occupied); white opaque -> free.
  const std::vector<std::uint8_t> rgba = {255, 255, 255, 0, 0, 0, 0, 255, 255, 255, 255, 255};
  write_png(dir.file("rgba.png"), 3, 1, 4, rgba.data());
  const std::vector<std::uint8_t> ga = {255, 0, 0, 255, 255, 255};  // the same as gray+alpha
  write_png(dir.file("ga.png"), 3, 1, 2, ga.data());
  for (const char* name : {"rgba.png", "ga.png"}) {
    write_file(dir.file("m.yaml"), map_yaml(name));
    StateGrid g;
    load_ros_map(dir.file("m.yaml"), &g);
    EXPECT_EQ(top_down(g), (std::vector<CellState>{kUnk, kOcc, kFree})) << name;
  }
}

TEST(RosMapModes, ColourPixelsUseTheMeanOfTheirChannels) {
  TempDir dir;
  // (0,0,255): mean 85, p 0.667 occupied; (0,255,255): mean 170, p 0.333 unknown;
  // (255,255,200): mean 236.7, p 0.072 free.
  const std::vector<std::uint8_t> px = {0, 0, 255, 0, 255, 255, 255, 255, 200};
  write_png(dir.file("m.png"), 3, 1, 3, px.data());
  write_file(dir.file("m.yaml"), map_yaml("m.png"));
  StateGrid g;
  load_ros_map(dir.file("m.yaml"), &g);
  EXPECT_EQ(top_down(g), (std::vector<CellState>{kOcc, kUnk, kFree}));
}

TEST(RosMapModes, RawModeReadsOccupancyPercentAndIgnoresNegate) {
  TempDir dir;
  // v / 100 against 0.65 / 0.196: 0 free, 19 free, 20 unknown, 65 unknown (not above), 66 occupied,
  // 100 occupied; 101 and 255 are unknown.
  const std::vector<std::uint8_t> px = {0, 19, 20, 65, 66, 100, 101, 255};
  const std::vector<CellState> want = {kFree, kFree, kUnk, kUnk, kOcc, kOcc, kUnk, kUnk};
  write_file(dir.file("m.pgm"), p5(8, 1, px));
  for (const char* negate : {"0", "1"}) {
    write_file(dir.file("m.yaml"), map_yaml("m.pgm", std::string("mode: raw\nnegate: ") + negate + "\n"));
    StateGrid g;
    load_ros_map(dir.file("m.yaml"), &g);
    EXPECT_EQ(top_down(g), want) << "negate " << negate;
  }
}

TEST(RosMapModes, SixteenBitAndPlainPgmImagesScaleByMaxval) {
  TempDir dir;
  // 16-bit P5, big-endian: 0 occupied, 254 * 257 free, 205 * 257 unknown.
  std::string p16 = "P5\n3 1\n65535\n";
  for (const unsigned v : {0u, 254u * 257u, 205u * 257u}) {
    p16 += static_cast<char>(v >> 8);
    p16 += static_cast<char>(v & 0xFF);
  }
  StateGrid g;
  load_ros_map(make_map(dir, "m16.pgm", p16), &g);
  EXPECT_EQ(top_down(g), (std::vector<CellState>{kOcc, kFree, kUnk}));
  // Plain P2 with maxval 100: p = 1 - v / 100.
  load_ros_map(make_map(dir, "m2.pgm", "P2\n3 1\n100\n0 100\n80\n"), &g);
  EXPECT_EQ(top_down(g), (std::vector<CellState>{kOcc, kFree, kUnk}));
}

// ---- saving --------------------------------------------------------------------------------------

StateGrid random_grid(int w, int h, const GridGeometry& base, unsigned seed) {
  GridGeometry geo = base;
  geo.width = w;
  geo.height = h;
  StateGrid g(geo);
  std::mt19937 rng(seed);
  for (std::size_t k = 0; k < g.size(); ++k) g[k] = static_cast<CellState>(rng() % 3);
  return g;
}

TEST(RosMapSave, RoundTripKeepsEveryCellAndTheExactGeometry) {
  TempDir dir;
  const GridGeometry geos[] = {
      {0, 0, 0.037f, -3.3f, 12.7f, 0.61f},
      {0, 0, 0.05f, -10.0f, -10.0f, 0.0f},
      {0, 0, 0.1f, 1e-7f, -123456.79f, -3.1415927f},
      {0, 0, 0.3333333f, 0.1f, 0.2f, 0.3f},
  };
  unsigned seed = 1;
  for (const GridGeometry& geo : geos) {
    const StateGrid a = random_grid(37, 23, geo, seed++);
    save_ros_map(dir.file("rt.yaml"), a);
    StateGrid b;
    RosMapMeta m;
    load_ros_map(dir.file("rt.yaml"), &b, &m);
    SCOPED_TRACE("resolution " + std::to_string(geo.resolution_m));
    expect_same_grid(a, b);
    EXPECT_EQ(m.image, "rt.pgm");
  }
}

TEST(RosMapSave, WritesNav2TrinaryPixelsTopRowFirst) {
  TempDir dir;
  StateGrid g(GridGeometry{3, 2, 0.5f, 0, 0, 0});
  // Bottom row (j = 0): occupied, free, unknown; top row (j = 1): free, free, occupied.
  const CellState cells[] = {kOcc, kFree, kUnk, kFree, kFree, kOcc};
  for (std::size_t k = 0; k < 6; ++k) g[k] = cells[k];
  save_ros_map(dir.file("s.yaml"), g);
  const std::string bytes = read_file(dir.file("s.pgm"));
  ASSERT_EQ(bytes.substr(0, 3), "P5\n");
  ASSERT_GE(bytes.size(), 6u);
  EXPECT_NE(bytes.find("\n3 2\n255\n"), std::string::npos);
  const std::string raster = bytes.substr(bytes.size() - 6);
  EXPECT_EQ(raster, std::string("\xfe\xfe\x00\x00\xfe\xcd", 6));
}

TEST(RosMapSave, YamlHasMapSaversKeysAndARelativeImageName) {
  TempDir dir;
  StateGrid g(GridGeometry{2, 2, 0.05f, -1.5f, 2.25f, 0.5f});
  g.fill(kUnk);
  RosMapSaveOptions opt;
  opt.occupied_thresh = 0.7;
  opt.free_thresh = 0.1;
  save_ros_map(dir.file("out.yaml"), g, opt);
  const std::string y = read_file(dir.file("out.yaml"));
  EXPECT_NE(y.find("image: out.pgm\n"), std::string::npos) << y;
  EXPECT_NE(y.find("mode: trinary\n"), std::string::npos) << y;
  EXPECT_NE(y.find("resolution: 0.05\n"), std::string::npos) << y;
  EXPECT_NE(y.find("origin: [-1.5, 2.25, 0.5]\n"), std::string::npos) << y;
  EXPECT_NE(y.find("negate: 0\n"), std::string::npos) << y;
  EXPECT_NE(y.find("occupied_thresh: 0.7\n"), std::string::npos) << y;
  EXPECT_NE(y.find("free_thresh: 0.1\n"), std::string::npos) << y;
  const RosMapMeta m = read_ros_map_yaml(dir.file("out.yaml"));
  EXPECT_EQ(m.occupied_thresh, 0.7);
  EXPECT_EQ(m.free_thresh, 0.1);
}

TEST(RosMapSave, ImageNamesThatNeedQuotingReadBack) {
  TempDir dir;
  StateGrid g(GridGeometry{1, 1, 0.05f, 0, 0, 0});
  g.fill(kOcc);
  save_ros_map(dir.file("it's a map # 1.yaml"), g);
  StateGrid b;
  RosMapMeta m;
  load_ros_map(dir.file("it's a map # 1.yaml"), &b, &m);
  EXPECT_EQ(m.image, "it's a map # 1.pgm");
  EXPECT_EQ(b.at(0, 0), kOcc);
}

TEST(RosMapSave, ThresholdsThatWouldMisreadTheSavedPixelsAreRefused) {
  TempDir dir;
  StateGrid g(GridGeometry{1, 1, 0.05f, 0, 0, 0});
  g.fill(kUnk);
  const double bad[][2] = {{0.65, 0.25},   // nav2's default free_thresh: 205 would read back as free
                           {1.0, 0.196},   // 0 would not be above it
                           {0.19, 0.1},    // 205 would read back as occupied
                           {0.65, 0.003},  // 254 would not be below it
                           {0.65, 0.65}};
  for (const auto& t : bad) {
    RosMapSaveOptions opt;
    opt.occupied_thresh = t[0];
    opt.free_thresh = t[1];
    try {
      save_ros_map(dir.file("t.yaml"), g, opt);
      ADD_FAILURE() << "accepted " << t[0] << " / " << t[1];
    } catch (const RosMapError& e) {
      EXPECT_NE(std::string(e.what()).find("would not read the saved pixels back"), std::string::npos) << e.what();
    }
  }
}

TEST(RosMapSave, BadGridsAndPathsAreRefused) {
  TempDir dir;
  StateGrid empty;
  EXPECT_THROW(save_ros_map(dir.file("e.yaml"), empty), RosMapError);
  StateGrid g(GridGeometry{2, 2, 0.05f, std::nanf(""), 0, 0});
  EXPECT_THROW(save_ros_map(dir.file("n.yaml"), g), RosMapError);
  StateGrid ok(GridGeometry{2, 2, 0.05f, 0, 0, 0});
  ok.fill(kFree);
  EXPECT_THROW(save_ros_map(dir.file("x.pgm"), ok), RosMapError);
  try {
    save_ros_map("/no/such/dir/m.yaml", ok);
    FAIL() << "expected RosMapError";
  } catch (const RosMapError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/dir/m"), std::string::npos) << e.what();
  }
}

// ---- errors --------------------------------------------------------------------------------------

TEST(RosMapErrors, MissingYamlIsNamed) {
  EXPECT_LOAD_ERROR("/no/such/map.yaml", "/no/such/map.yaml: cannot open");
}

TEST(RosMapErrors, YamlSyntaxErrorGivesFileAndLine) {
  TempDir dir;
  const std::string yaml = dir.file("bad.yaml");
  write_file(yaml, "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0\n");
  EXPECT_LOAD_ERROR(yaml, yaml + ":3: flow sequence not closed");
}

TEST(RosMapErrors, EachRequiredKeyIsNamedWhenMissing) {
  TempDir dir;
  write_file(dir.file("m.pgm"), p5(1, 1, {0}));
  for (const char* key : {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"}) {
    write_file(dir.file("m.yaml"), map_yaml("m.pgm", "", key));
    EXPECT_LOAD_ERROR(dir.file("m.yaml"), std::string("missing key '") + key + "'");
  }
}

TEST(RosMapErrors, BadResolutionIsRefused) {
  TempDir dir;
  write_file(dir.file("m.pgm"), p5(1, 1, {0}));
  for (const char* r : {"0", "-0.05", ".inf", ".nan", "1e-60", "1e300"}) {
    write_file(dir.file("m.yaml"), map_yaml("m.pgm", std::string("resolution: ") + r + "\n"));
    EXPECT_LOAD_ERROR(dir.file("m.yaml"), "'resolution': must be a positive finite number");
  }
  write_file(dir.file("m.yaml"), map_yaml("m.pgm", "resolution: fine\n"));
  EXPECT_LOAD_ERROR(dir.file("m.yaml"), "'resolution': expected a number, found 'fine'");
}

TEST(RosMapErrors, OriginMustBeThreeFiniteNumbers) {
  TempDir dir;
  write_file(dir.file("m.pgm"), p5(1, 1, {0}));
  const std::pair<const char*, const char*> cases[] = {
      {"[1, 2]", "must be [x, y, yaw] (3 numbers), found 2"},
      {"[1, 2, 3, 4]", "found 4"},
      {"5", "expected a sequence of numbers, found a scalar"},
      {"[1, .nan, 0]", "'origin[1]': must be a finite number"},
      {"[1, 2, x]", "'origin[2]': expected a number, found 'x'"},
  };
  for (const auto& c : cases) {
    write_file(dir.file("m.yaml"), map_yaml("m.pgm", std::string("origin: ") + c.first + "\n"));
    EXPECT_LOAD_ERROR(dir.file("m.yaml"), c.second);
  }
}

TEST(RosMapErrors, ResolutionOutsideItsBoundsIsRefused) {
  // 1e-30 m per cell (or 1e30) loaded and planned nonsense: every cell a point, or the map a galaxy.
  TempDir dir;
  write_file(dir.file("m.pgm"), p5(1, 1, {0}));
  for (const char* r : {"1e-30", "0.000999", "100.001", "1e30"}) {
    write_file(dir.file("m.yaml"), map_yaml("m.pgm", std::string("resolution: ") + r + "\n"));
    EXPECT_LOAD_ERROR(dir.file("m.yaml"), std::string("'resolution': must be within [0.001, 100] m per cell, found ") + r);
  }
  for (const char* r : {"0.001", "100"}) {
    write_file(dir.file("m.yaml"), map_yaml("m.pgm", std::string("resolution: ") + r + "\n"));
    EXPECT_NO_THROW(stereonav::io::read_ros_map_yaml(dir.file("m.yaml"))) << r;
  }
}

TEST(RosMapErrors, OriginOutsideItsBoundsIsRefused) {
  TempDir dir;
  write_file(dir.file("m.pgm"), p5(1, 1, {0}));
  const std::pair<const char*, const char*> cases[] = {
      {"[1e30, 0, 0]", "'origin[0]': must be within [-1e+06, 1e+06] m, found 1e30"},
      {"[0, -1000000.5, 0]", "'origin[1]': must be within [-1e+06, 1e+06] m, found -1000000.5"},
  };
  for (const auto& c : cases) {
    write_file(dir.file("m.yaml"), map_yaml("m.pgm", std::string("origin: ") + c.first + "\n"));
    EXPECT_LOAD_ERROR(dir.file("m.yaml"), c.second);
  }
  write_file(dir.file("m.yaml"), map_yaml("m.pgm", "origin: [-1000000, 1000000, 0]\n"));
  const auto meta = stereonav::io::read_ros_map_yaml(dir.file("m.yaml"));
  EXPECT_EQ(meta.origin_x_m, -1e6);
  EXPECT_EQ(meta.origin_y_m, 1e6);
}

TEST(RosMapErrors, ThresholdsMustBeInUnitRangeAndOrdered) {
  TempDir dir;
  write_file(dir.file("m.pgm"), p5(1, 1, {0}));
  const std::pair<const char*, const char*> cases[] = {
      {"occupied_thresh: 1.5\n", "'occupied_thresh': must be in [0, 1], found 1.5"},
      {"free_thresh: -0.1\n", "'free_thresh': must be in [0, 1], found -0.1"},
      {"free_thresh: .nan\n", "'free_thresh': must be in [0, 1]"},
      {"free_thresh: 0.7\n", "'free_thresh': must be below occupied_thresh (0.65), found 0.7"},
      {"free_thresh: 0.65\n", "must be below occupied_thresh"},
  };
  for (const auto& c : cases) {
    write_file(dir.file("m.yaml"), map_yaml("m.pgm", c.first));
    EXPECT_LOAD_ERROR(dir.file("m.yaml"), c.second);
  }
}

TEST(RosMapErrors, UnknownModeAndBadNegateAreRefused) {
  TempDir dir;
  write_file(dir.file("m.pgm"), p5(1, 1, {0}));
  write_file(dir.file("m.yaml"), map_yaml("m.pgm", "mode: ternary\n"));
  EXPECT_LOAD_ERROR(dir.file("m.yaml"), ":7: 'mode': unknown mode 'ternary' (expected trinary, scale or raw)");
  write_file(dir.file("m.yaml"), map_yaml("m.pgm", "mode: [trinary]\n"));
  EXPECT_LOAD_ERROR(dir.file("m.yaml"), "'mode': expected a string");
  write_file(dir.file("m.yaml"), map_yaml("m.pgm", "negate: 2\n"));
  EXPECT_LOAD_ERROR(dir.file("m.yaml"), "'negate': must be 0 or 1, found 2");
  write_file(dir.file("m.yaml"), map_yaml("m.pgm", "negate: maybe\n"));
  EXPECT_LOAD_ERROR(dir.file("m.yaml"), "'negate': must be 0 or 1, found 'maybe'");
}

TEST(RosMapErrors, ImageMustBeANonEmptyString) {
  TempDir dir;
  write_file(dir.file("m.yaml"), map_yaml("''"));
  EXPECT_LOAD_ERROR(dir.file("m.yaml"), "'image': is empty");
  write_file(dir.file("m.yaml"), map_yaml("[a.pgm]"));
  EXPECT_LOAD_ERROR(dir.file("m.yaml"), "'image': expected a string, found a sequence");
  write_file(dir.file("m.yaml"), "- image: m.pgm\n");
  EXPECT_LOAD_ERROR(dir.file("m.yaml"), "expected a mapping of map metadata");
}

TEST(RosMapErrors, MissingImageFileNamesTheResolvedPath) {
  TempDir dir;
  write_file(dir.file("m.yaml"), map_yaml("nothere.pgm"));
  const std::string msg = load_error(dir.file("m.yaml"));
  EXPECT_EQ(msg.rfind(dir.file("m.yaml") + ": image 'nothere.pgm': cannot open " + dir.file("nothere.pgm"), 0), 0u)
      << msg;
}

TEST(RosMapErrors, ImageErrorsNameTheYamlAndTheImage) {
  TempDir dir;
  const std::string yaml = make_map(dir, "m.pgm", "P5\n4 x\n255\n");
  EXPECT_LOAD_ERROR(yaml, yaml + ": image 'm.pgm': " + dir.file("m.pgm") + ": bad header height: not a number");
}

TEST(RosMapErrors, BadPgmHeadersAreRefused) {
  TempDir dir;
  const std::pair<std::string, const char*> cases[] = {
      {"P5\n4 x\n255\n", "bad header height: not a number"},
      {"P5\n0 3\n255\n", "bad header: image is 0 x 3"},
      {"P5\n4 3\n255", "truncated: no pixel data after the header"},
      {"P5\n4 3\n255x", "maxval is not followed by whitespace"},
      {"P54 3 255\n", "no whitespace after the magic"},
      {"P5\n4 3\n", "truncated: no header maxval"},
      {"P5\n4 3\n1234567890\n", "too many digits"},
      {"P6\n4 3\n255\n", "not a PGM (P5/P2) or PNG image"},
      {"BM6\0\0\0", "not a PGM (P5/P2) or PNG image"},
  };
  for (const auto& c : cases) {
    const std::string yaml = make_map(dir, "m.pgm", c.first);
    EXPECT_LOAD_ERROR(yaml, c.second);
  }
}

TEST(RosMapErrors, TruncatedPgmDataIsReportedWithBothSizes) {
  TempDir dir;
  const std::string yaml = make_map(dir, "m.pgm", p5(4, 3, std::vector<std::uint8_t>(11, 254)));
  EXPECT_LOAD_ERROR(yaml, "truncated: 4 x 3 pixels need 12 bytes of data, the file has 11");
  const std::string yaml16 = make_map(dir, "m16.pgm", "P5\n2 1\n1000\n\x01\x02\x03");
  EXPECT_LOAD_ERROR(yaml16, "need 4 bytes of data, the file has 3");
  const std::string plain = make_map(dir, "p2.pgm", "P2\n3 2\n255\n1 2 3\n4 5    \n");
  EXPECT_LOAD_ERROR(plain, "truncated: plain data holds 5 samples, the header says 6");
  const std::string short_plain = make_map(dir, "p2s.pgm", "P2\n3 2\n255\n1 2 3\n4 5");
  EXPECT_LOAD_ERROR(short_plain, "truncated: 6 plain samples cannot fit in 10 bytes");
}

TEST(RosMapErrors, PgmMaxvalOutOfRangeIsRefused) {
  TempDir dir;
  EXPECT_LOAD_ERROR(make_map(dir, "a.pgm", "P5\n1 1\n0\n\x00"), "maxval 0 out of range (1..65535)");
  EXPECT_LOAD_ERROR(make_map(dir, "b.pgm", "P5\n1 1\n65536\n\x00\x00"), "maxval 65536 out of range");
  EXPECT_LOAD_ERROR(make_map(dir, "c.pgm", "P5\n2 1\n100\n\x10\xc8"), "pixel 1,0 is 200, above maxval 100");
  EXPECT_LOAD_ERROR(make_map(dir, "d.pgm", "P2\n2 1\n100\n5 101\n"), "pixel 1,0 is 101, above maxval 100");
}

TEST(RosMapErrors, ImagesAboveTheSizeLimitAreRefusedBeforeReadingPixels) {
  TempDir dir;
  EXPECT_LOAD_ERROR(make_map(dir, "a.pgm", "P5\n20001 1\n255\n\x00"), "above the reader's limit of 20000");
  EXPECT_LOAD_ERROR(make_map(dir, "b.pgm", "P5\n1 20001\n255\n\x00"), "above the reader's limit");
  // 20000 x 20000 is within the limit: the header is accepted and the missing data reported.
  EXPECT_LOAD_ERROR(make_map(dir, "c.pgm", "P5\n20000 20000\n255\n\x00"), "need 400000000 bytes");
}

TEST(RosMapErrors, CorruptPngImagesAreRefused) {
  TempDir dir;
  const std::uint8_t px[4] = {0, 254, 205, 0};
  write_png(dir.file("ok.png"), 2, 2, 1, px);
  const std::string good = read_file(dir.file("ok.png"));
  std::string bad_crc = good;
  bad_crc[bad_crc.find("IDAT") + 5] ^= 0x20;
  EXPECT_LOAD_ERROR(make_map(dir, "c.png", bad_crc), "c.png: IDAT: ");  // zlib or the CRC check, whichever sees it first
  EXPECT_LOAD_ERROR(make_map(dir, "t.png", good.substr(0, good.size() / 2)), "t.png");
  // And the undamaged file loads. (Palette, 16-bit and interlaced map images: test_png's RosMapPng.)
  StateGrid g;
  load_ros_map(make_map(dir, "ok.png", good), &g);
  EXPECT_EQ(top_down(g), (std::vector<CellState>{kOcc, kFree, kUnk, kOcc}));
}

// ---- PGM reader ----------------------------------------------------------------------------------

PgmImage pgm(const std::string& s) {
  return parse_pgm(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

TEST(Pgm, CommentsMayAppearAnywhereInTheHeader) {
  const PgmImage a = pgm("P5# after magic\n# own line\n3# mid\n 2\n#before maxval\n255# before raster\n\x01\x02\x03\x04\x05\x06");
  ASSERT_EQ(a.width, 3);
  ASSERT_EQ(a.height, 2);
  EXPECT_EQ(a.maxval, 255);
  EXPECT_EQ(a.pixels, (std::vector<std::uint16_t>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(a.at(2, 1), 6);
}

TEST(Pgm, PlainAndSixteenBitSamples) {
  const PgmImage p = pgm("P2\n# plain\n2 2\n65535\n0 65535\n  7\n\n# c\n 300\n");
  EXPECT_EQ(p.maxval, 65535);
  EXPECT_EQ(p.pixels, (std::vector<std::uint16_t>{0, 65535, 7, 300}));
  const PgmImage b = pgm(std::string("P5 2 1 300\n\x01\x2c\x00\x07", 15));
  EXPECT_EQ(b.pixels, (std::vector<std::uint16_t>{300, 7}));
}

TEST(Pgm, BytesAfterTheRasterAreIgnored) {
  const PgmImage a = pgm(p5(2, 1, {9, 8}) + "P5\n1 1\n255\n\x00");
  EXPECT_EQ(a.pixels, (std::vector<std::uint16_t>{9, 8}));
}

TEST(Pgm, WriteThenReadGivesTheSamePixels) {
  TempDir dir;
  std::vector<std::uint8_t> px(17 * 5);
  for (std::size_t k = 0; k < px.size(); ++k) px[k] = static_cast<std::uint8_t>(k * 37);
  stereonav::io::write_pgm(dir.file("w.pgm"), 17, 5, px.data(), "made by a test");
  const PgmImage img = read_pgm(dir.file("w.pgm"));
  ASSERT_EQ(img.width, 17);
  ASSERT_EQ(img.height, 5);
  for (std::size_t k = 0; k < px.size(); ++k) ASSERT_EQ(img.pixels[k], px[k]);
  EXPECT_EQ(read_file(dir.file("w.pgm")).substr(0, 20), "P5\n# made by a test\n");
  EXPECT_THROW(format_pgm(0, 1, px.data()), PgmError);
  EXPECT_THROW(format_pgm(1, 1, px.data(), "two\nlines"), PgmError);
  EXPECT_THROW(read_pgm(dir.file("none.pgm")), PgmError);
}

TEST(Pgm, EveryTruncationFailsCleanly) {
  for (const std::string& full : {p5(3, 2, {1, 2, 3, 4, 5, 6}), std::string("P2\n3 2\n9\n1 2 3\n4 5 6\n"),
                                  std::string("P5\n2 1\n999\n\x01\x02\x03\x04", 15)}) {
    for (std::size_t len = 0; len + 1 < full.size(); ++len) {
      try {
        const PgmImage img = pgm(full.substr(0, len));
        // Only a cut inside trailing whitespace of a plain file can still parse.
        EXPECT_EQ(img.pixels.size(), 6u) << "cut at " << len;
      } catch (const PgmError&) {
      }
    }
  }
}

TEST(Pgm, RandomByteCorruptionFailsCleanly) {
  const std::string base = "P2\n# c\n4 3\n200\n1 2 3 4\n5 6 7 8\n9 10 11 12\n";
  std::mt19937 rng(5);
  for (int trial = 0; trial < 3000; ++trial) {
    std::string s = (trial % 2 == 0) ? base : p5(4, 3, std::vector<std::uint8_t>(12, 7));
    for (int k = 0; k < 2; ++k) s[rng() % s.size()] = static_cast<char>(rng() % 3 == 0 ? rng() : "0123456789 #\nP"[rng() % 15]);
    try {
      const PgmImage img = pgm(s);
      EXPECT_EQ(img.pixels.size(), static_cast<std::size_t>(img.width) * img.height);
    } catch (const PgmError&) {
    }
  }
}

}  // namespace
