// ROS map_server map loading (YAML + PGM/PNG image -> StateGrid) and saving (nav2 map_saver's
// trinary output). The pixel rules follow nav2_map_server's documentation; see docs/formats-map.md.
#include "stereonav/io/ros_map.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <system_error>
#include <vector>

#include "stereonav/io/pgm.h"
#include "stereonav/io/png.h"
#include "stereonav/io/yaml_subset.h"

namespace stereonav::io {

namespace fs = std::filesystem;
using map::CellState;

const char* to_string(RosMapMeta::Mode mode) {
  switch (mode) {
    case RosMapMeta::Mode::kTrinary: return "trinary";
    case RosMapMeta::Mode::kScale: return "scale";
    case RosMapMeta::Mode::kRaw: return "raw";
  }
  return "unknown";
}

namespace {

// The saved pixel values (nav2 map_saver, trinary) and the p = (255 - v) / 255 they read back as.
constexpr std::uint8_t kSavedOccupied = 0;
constexpr std::uint8_t kSavedFree = 254;
constexpr std::uint8_t kSavedUnknown = 205;

std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

// Text that reads back (as a double, then cast to float) to exactly `f`: the shortest float text
// when that survives the double detour, else every digit of the float's double value.
std::string float_text(float f) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), f);
  double back = 0;
  std::from_chars(buf, r.ptr, back);
  if (static_cast<float>(back) == f) return std::string(buf, r.ptr);
  std::snprintf(buf, sizeof(buf), "%.17g", static_cast<double>(f));
  return buf;
}

bool finite_float(double v) {
  return std::isfinite(v) && std::fabs(v) <= static_cast<double>(std::numeric_limits<float>::max());
}

RosMapMeta parse_meta(const yaml::Node& root, const std::string& yaml_path) {
  if (!root.is_mapping()) root.fail("expected a mapping of map metadata (image, resolution, origin, ...)");
  RosMapMeta m;

  const yaml::Node& image = root.at("image");
  m.image = image.as_string();
  if (m.image.empty()) image.fail("is empty (expected the image file's path)");
  const fs::path ip(m.image);
  m.image_path = ip.is_absolute() ? m.image : (fs::path(yaml_path).parent_path() / ip).string();

  const yaml::Node& res = root.at("resolution");
  m.resolution_m = res.as_double();
  if (!(m.resolution_m > 0.0) || !finite_float(m.resolution_m) || !(static_cast<float>(m.resolution_m) > 0.0f)) {
    res.fail("must be a positive finite number of metres per cell, found " + res.text());
  }
  if (m.resolution_m < kRosMapMinResolutionM || m.resolution_m > kRosMapMaxResolutionM) {
    res.fail("must be within [" + shortest(kRosMapMinResolutionM) + ", " + shortest(kRosMapMaxResolutionM) +
             "] m per cell, found " + res.text());
  }

  const yaml::Node& origin = root.at("origin");
  const std::vector<double> o = origin.as_doubles();
  if (o.size() != 3) origin.fail("must be [x, y, yaw] (3 numbers), found " + std::to_string(o.size()));
  for (std::size_t i = 0; i < 3; ++i) {
    if (!finite_float(o[i])) origin[i].fail("must be a finite number, found " + origin[i].text());
  }
  for (std::size_t i = 0; i < 2; ++i) {
    if (std::fabs(o[i]) > kRosMapMaxOriginM) {
      char bound[32];
      std::snprintf(bound, sizeof(bound), "%g", kRosMapMaxOriginM);
      origin[i].fail(std::string("must be within [-") + bound + ", " + bound + "] m, found " + origin[i].text());
    }
  }
  m.origin_x_m = o[0];
  m.origin_y_m = o[1];
  m.origin_yaw_rad = o[2];

  // nav2 reads negate as an int, falling back to a bool.
  const yaml::Node& negate = root.at("negate");
  int nv = -1;
  try {
    nv = negate.as_int();
  } catch (const yaml::YamlError&) {
    try {
      nv = negate.as_bool() ? 1 : 0;
    } catch (const yaml::YamlError&) {
      negate.fail("must be 0 or 1, found " + (negate.is_scalar() ? "'" + negate.text() + "'" : std::string("no scalar")));
    }
  }
  if (nv != 0 && nv != 1) negate.fail("must be 0 or 1, found " + negate.text());
  m.negate = nv == 1;

  const yaml::Node& occ = root.at("occupied_thresh");
  const yaml::Node& fre = root.at("free_thresh");
  m.occupied_thresh = occ.as_double();
  m.free_thresh = fre.as_double();
  if (!(m.occupied_thresh >= 0.0 && m.occupied_thresh <= 1.0)) occ.fail("must be in [0, 1], found " + occ.text());
  if (!(m.free_thresh >= 0.0 && m.free_thresh <= 1.0)) fre.fail("must be in [0, 1], found " + fre.text());
  if (!(m.free_thresh < m.occupied_thresh)) {
    fre.fail("must be below occupied_thresh (" + occ.text() + "), found " + fre.text());
  }

  if (const yaml::Node* mode = root.find("mode")) {
    const std::string s = mode->as_string();
    if (s == "trinary") {
      m.mode = RosMapMeta::Mode::kTrinary;
    } else if (s == "scale") {
      m.mode = RosMapMeta::Mode::kScale;
    } else if (s == "raw") {
      m.mode = RosMapMeta::Mode::kRaw;
    } else {
      mode->fail("unknown mode '" + s + "' (expected trinary, scale or raw)");
    }
  }
  return m;
}

CellState threshold(double p, const RosMapMeta& m) {
  if (p > m.occupied_thresh) return CellState::kOccupied;
  if (p < m.free_thresh) return CellState::kFree;
  return CellState::kUnknown;
}

// The cell for a pixel whose averaged channels sum to `sum` out of `full` (n channels x max value).
CellState classify(std::uint32_t sum, std::uint32_t full, const RosMapMeta& m) {
  const double shade = static_cast<double>(sum) / static_cast<double>(full);
  if (m.mode == RosMapMeta::Mode::kRaw) {
    const double v = std::round(shade * 255.0);
    return v <= 100.0 ? threshold(v / 100.0, m) : CellState::kUnknown;
  }
  return threshold(m.negate ? shade : 1.0 - shade, m);
}

// Every possible channel sum 0..full mapped to its cell: images hold few distinct values.
std::vector<CellState> make_table(std::uint32_t full, const RosMapMeta& m) {
  std::vector<CellState> t(full + 1);
  for (std::uint32_t s = 0; s <= full; ++s) t[s] = classify(s, full, m);
  return t;
}

void size_grid(int width, int height, const RosMapMeta& m, const std::string& yaml_path, map::StateGrid* grid) {
  if (width > kRosMapMaxSide || height > kRosMapMaxSide) {
    throw RosMapError(yaml_path + ": image " + m.image_path + " is " + std::to_string(width) + " x " +
                      std::to_string(height) + ", above the limit of " + std::to_string(kRosMapMaxSide) + " per side");
  }
  map::GridGeometry g;
  g.width = width;
  g.height = height;
  g.resolution_m = static_cast<float>(m.resolution_m);
  g.origin_x_m = static_cast<float>(m.origin_x_m);
  g.origin_y_m = static_cast<float>(m.origin_y_m);
  g.origin_yaw_rad = static_cast<float>(m.origin_yaw_rad);
  grid->reserve_at_init(g);
}

void fill_from_pgm(const PgmImage& img, const RosMapMeta& m, map::StateGrid* grid) {
  const std::vector<CellState> table = make_table(static_cast<std::uint32_t>(img.maxval), m);
  for (int y = 0; y < img.height; ++y) {
    const int j = img.height - 1 - y;  // image row 0 is the map's top
    for (int x = 0; x < img.width; ++x) grid->at(x, j) = table[img.at(x, y)];
  }
}

void fill_from_png(const PngImage& img, const RosMapMeta& m, map::StateGrid* grid) {
  const bool has_alpha = img.channels == 2 || img.channels == 4;
  const bool alpha_averaged = has_alpha && m.mode == RosMapMeta::Mode::kTrinary;
  const bool alpha_unknown = has_alpha && m.mode == RosMapMeta::Mode::kScale;
  // Gray counts as three equal colour channels, so gray+alpha averages like RGBA.
  const std::uint32_t n = 3 + (alpha_averaged ? 1 : 0);
  const std::vector<CellState> table = make_table(255 * n, m);
  const int colour = img.channels >= 3 ? 3 : 1;
  for (int y = 0; y < img.height; ++y) {
    const int j = img.height - 1 - y;
    for (int x = 0; x < img.width; ++x) {
      std::uint32_t sum = 0;
      if (colour == 3) {
        sum = static_cast<std::uint32_t>(img.at(x, y, 0)) + img.at(x, y, 1) + img.at(x, y, 2);
      } else {
        sum = 3u * img.at(x, y, 0);
      }
      const std::uint8_t alpha = has_alpha ? img.at(x, y, img.channels - 1) : 255;
      if (alpha_averaged) sum += alpha;
      grid->at(x, j) = (alpha_unknown && alpha != 255) ? CellState::kUnknown : table[sum];
    }
  }
}

}  // namespace

RosMapMeta read_ros_map_yaml(const std::string& yaml_path) {
  try {
    return parse_meta(yaml::read_file(yaml_path), yaml_path);
  } catch (const yaml::YamlError& e) {
    throw RosMapError(e.what());  // already "<file>:<line>: ..."
  }
}

void load_ros_map(const std::string& yaml_path, map::StateGrid* grid, RosMapMeta* meta) {
  if (grid == nullptr) throw RosMapError(yaml_path + ": load_ros_map: null grid");
  const RosMapMeta m = read_ros_map_yaml(yaml_path);
  const std::string& path = m.image_path;
  const std::string where = yaml_path + ": image '" + m.image + "'";

  std::error_code ec;
  if (fs::is_directory(path, ec)) throw RosMapError(where + ": " + path + " is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RosMapError(where + ": cannot open " + path + ": " + std::strerror(errno));
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw RosMapError(where + ": read error on " + path);

  static constexpr std::array<std::uint8_t, 8> kPngSig = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  const bool is_png = bytes.size() >= 8 && std::equal(kPngSig.begin(), kPngSig.end(), bytes.begin());
  const bool is_pgm = bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '2');
  try {
    if (is_png) {
      const PngImage img = parse_png(bytes.data(), bytes.size(), path);
      size_grid(img.width, img.height, m, yaml_path, grid);
      fill_from_png(img, m, grid);
    } else if (is_pgm) {
      const PgmImage img = parse_pgm(bytes.data(), bytes.size(), path);
      size_grid(img.width, img.height, m, yaml_path, grid);
      fill_from_pgm(img, m, grid);
    } else {
      throw RosMapError(where + ": " + path + " is not a PGM (P5/P2) or PNG image");
    }
  } catch (const PngError& e) {
    throw RosMapError(where + ": " + e.what());
  } catch (const PgmError& e) {
    throw RosMapError(where + ": " + e.what());
  }
  if (meta != nullptr) *meta = m;
}

void save_ros_map(const std::string& yaml_path, const map::StateGrid& grid, const RosMapSaveOptions& options) {
  const std::string who = yaml_path + ": save_ros_map: ";
  const map::GridGeometry& g = grid.geometry();
  if (!g.valid()) {
    throw RosMapError(who + "invalid grid geometry (" + std::to_string(g.width) + " x " + std::to_string(g.height) +
                      " at " + std::to_string(g.resolution_m) + " m)");
  }
  if (grid.size() != g.cell_count()) {
    throw RosMapError(who + "grid holds " + std::to_string(grid.size()) + " cells, its geometry " +
                      std::to_string(g.cell_count()));
  }
  if (g.width > kRosMapMaxSide || g.height > kRosMapMaxSide) {
    throw RosMapError(who + "grid is " + std::to_string(g.width) + " x " + std::to_string(g.height) +
                      ", above the limit of " + std::to_string(kRosMapMaxSide) + " per side");
  }
  if (!std::isfinite(g.origin_x_m) || !std::isfinite(g.origin_y_m) || !std::isfinite(g.origin_yaw_rad)) {
    throw RosMapError(who + "grid origin is not finite");
  }
  const double occ = options.occupied_thresh, fre = options.free_thresh;
  const double p_unknown = (255.0 - kSavedUnknown) / 255.0, p_free = (255.0 - kSavedFree) / 255.0;
  if (!(occ < 1.0 && occ >= p_unknown && fre <= p_unknown && fre > p_free && fre < occ)) {
    throw RosMapError(who + "thresholds occupied " + shortest(occ) + ", free " + shortest(fre) +
                      " would not read the saved pixels back (need 50/255 <= occupied_thresh < 1 and 1/255 < "
                      "free_thresh <= 50/255 = 0.196...)");
  }

  fs::path pgm_path(yaml_path);
  if (pgm_path.extension() == ".pgm") throw RosMapError(who + "the YAML path ends in .pgm, where the image goes");
  pgm_path.replace_extension(".pgm");
  const std::string image_name = pgm_path.filename().string();
  if (image_name.find_first_of("\r\n") != std::string::npos) throw RosMapError(who + "file name holds a newline");

  std::vector<std::uint8_t> pixels(g.cell_count());
  for (int y = 0; y < g.height; ++y) {
    const int j = g.height - 1 - y;  // image row 0 is the map's top
    for (int x = 0; x < g.width; ++x) {
      const CellState c = grid.at(x, j);
      pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(g.width) + static_cast<std::size_t>(x)] =
          c == CellState::kOccupied ? kSavedOccupied : c == CellState::kFree ? kSavedFree : kSavedUnknown;
    }
  }
  char comment[96];
  std::snprintf(comment, sizeof(comment), "CREATOR: stereonav save_ros_map %.3f m/pix",
                static_cast<double>(g.resolution_m));
  try {
    write_pgm(pgm_path.string(), g.width, g.height, pixels.data(), comment);
  } catch (const PgmError& e) {
    throw RosMapError(who + e.what());
  }

  // Single-quoted unless plainly safe, so names with ': ' or '#' read back as written.
  bool plain = !image_name.empty();
  for (const char c : image_name) {
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
          c == '.')) {
      plain = false;
    }
  }
  if (!image_name.empty() && image_name[0] == '-') plain = false;
  std::string quoted_name = "'";
  for (const char c : image_name) quoted_name += c == '\'' ? std::string("''") : std::string(1, c);
  quoted_name += "'";

  std::string text;
  text += "image: " + (plain ? image_name : quoted_name) + "\n";
  text += "mode: trinary\n";
  text += "resolution: " + float_text(g.resolution_m) + "\n";
  text += "origin: [" + float_text(g.origin_x_m) + ", " + float_text(g.origin_y_m) + ", " + float_text(g.origin_yaw_rad) +
       "]\n";
  text += "negate: 0\n";
  text += "occupied_thresh: " + shortest(occ) + "\n";
  text += "free_thresh: " + shortest(fre) + "\n";
  std::ofstream out(yaml_path, std::ios::binary | std::ios::trunc);
  if (!out) throw RosMapError(who + "cannot create: " + std::strerror(errno));
  out << text;
  out.close();
  if (!out) throw RosMapError(who + "write error");
}

}  // namespace stereonav::io
