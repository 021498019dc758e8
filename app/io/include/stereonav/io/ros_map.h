// ROS map_server maps (a YAML file naming a PGM or PNG image) loaded into and saved from a
// stereonav::map::StateGrid. Load time only: allocates and throws.
#pragma once

#include <stdexcept>
#include <string>

#include "stereonav/algo/map/grid.h"

namespace stereonav::io {

class RosMapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Largest map side accepted (cells), on load and on save: matches the image readers' limits.
inline constexpr int kRosMapMaxSide = 20000;
// Bounds of the YAML's `resolution` (m per cell) and of |origin x|, |origin y| (m): outside them a
// map is a mistake (1e-30 or 1e30 loaded and planned nonsense), refused with the key and value.
// A millimetre grid to 100 m cells; a million metres is farther than any robot site's frame.
inline constexpr double kRosMapMinResolutionM = 1e-3;
inline constexpr double kRosMapMaxResolutionM = 100.0;
inline constexpr double kRosMapMaxOriginM = 1e6;

// A map YAML's contents, validated.
struct RosMapMeta {
  enum class Mode { kTrinary, kScale, kRaw };

  std::string image;       // as written in the YAML
  std::string image_path;  // resolved: absolute as written, else relative to the YAML's directory
  double resolution_m = 0.05;   // metres per cell
  double origin_x_m = 0.0;      // map-frame pose of the lower-left pixel's lower-left corner
  double origin_y_m = 0.0;
  double origin_yaw_rad = 0.0;  // counter-clockwise
  bool negate = false;          // true: white is occupied (p = value / max instead of 1 - value / max)
  double occupied_thresh = 0.65;  // p above it: occupied
  double free_thresh = 0.196;     // p below it: free; between the two: unknown
  Mode mode = Mode::kTrinary;     // `mode` is optional; trinary when absent
};

// Parses and validates a map YAML without reading the image. Throws RosMapError naming the file,
// the line and the problem: unreadable file, YAML syntax, a missing key (image, resolution, origin,
// negate, occupied_thresh, free_thresh), resolution <= 0 or non-finite, origin not 3 finite
// numbers, thresholds outside [0, 1] or free_thresh >= occupied_thresh, negate not 0/1 (true/false
// also accepted, as nav2 does), an unknown mode. Unknown keys are ignored.
RosMapMeta read_ros_map_yaml(const std::string& yaml_path);

// Loads the YAML and its image (PGM P5/P2 or 8-bit PNG, told apart by content) into `grid`, sized
// with reserve_at_init to the image (one cell per pixel; image row 0 is the grid's top row).
// Pixel -> cell as map_server does, reduced to CellState:
//   shade = mean of the colour channels / max (gray counts as R = G = B; in trinary mode an alpha
//   channel is averaged in too, as nav2 does), p = negate ? shade : 1 - shade;
//   trinary, scale: p > occupied_thresh -> occupied, p < free_thresh -> free, else unknown; in scale
//   mode a pixel that is not fully opaque is unknown;
//   raw: v = round(255 * shade) is an occupancy percent when 0..100 (p = v / 100, thresholded as
//   above), unknown above 100; negate does not apply (as nav2).
// Throws RosMapError (file and problem) for everything read_ros_map_yaml refuses and for a missing,
// unsupported, corrupt or truncated image or one above kRosMapMaxSide per side. `grid` is
// unspecified after a throw. `meta`, when given, receives the YAML's contents.
void load_ros_map(const std::string& yaml_path, map::StateGrid* grid, RosMapMeta* meta = nullptr);

struct RosMapSaveOptions {
  // Written to the YAML. They must read the saved pixels back as saved: 0 (occupied) needs
  // occupied_thresh < 1, 205 (unknown, p = 50/255 = 0.196...) needs free_thresh <= 50/255 <=
  // occupied_thresh, 254 (free, p = 1/255) needs free_thresh > 1/255. nav2's map_saver default
  // free_thresh 0.25 fails this (it reloads unknown as free), so the default is ROS 1's 0.196.
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
};

// Saves as nav2's map_saver does in trinary mode: `<yaml_path minus extension>.pgm` (P5, maxval
// 255: occupied 0, free 254, unknown 205; image row 0 = the grid's top row) and the YAML at
// yaml_path (image: the PGM's file name only, mode: trinary, resolution, origin [x, y, yaw],
// negate: 0, the thresholds), numbers written so they read back to the same float. Throws
// RosMapError for an invalid grid (bad geometry, size not width * height, a side above
// kRosMapMaxSide, non-finite origin), thresholds that would not read the map back, a yaml_path
// ending in ".pgm", or a file that cannot be written.
void save_ros_map(const std::string& yaml_path, const map::StateGrid& grid, const RosMapSaveOptions& options = {});

// "trinary", "scale", "raw".
const char* to_string(RosMapMeta::Mode mode);

}  // namespace stereonav::io
