// Reading and writing PCL's PCD point-cloud files (ascii, binary, binary_compressed) as x y z clouds.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "stereonav/algo/cloud/point_cloud.h"

namespace stereonav::io {

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

// Refusal limit for POINTS: far above any camera frame, low enough that a corrupt header cannot
// make the reader ask for gigabytes.
inline constexpr std::size_t kPcdMaxPoints = 100'000'000;

// What a PCD header said, as returned by the readers.
struct PcdInfo {
  std::uint32_t width = 0;
  std::uint32_t height = 1;
  std::size_t points = 0;
  PcdEncoding encoding = PcdEncoding::kAscii;
  std::string fields;   // field names in file order, space separated, e.g. "x y z rgba"
  std::string version;  // as written after VERSION, e.g. "0.7" or ".7"; empty when absent
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};  // tx ty tz qw qx qy qz; default if absent
};

class PcdError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads the x, y, z fields of a PCD file into `out` (calls out.reserve_at_init(points): load time,
// allocates). Organized clouds keep width/height; NaN points are kept as NaN. x/y/z may be F4 or
// F8 (converted to float); other fields are skipped. Throws PcdError naming the file and the
// problem on any bad input; `out` is unspecified after a throw.
PcdInfo read_pcd(const std::string& path, cloud::PointCloud& out);

// The same from a file already in memory (the fuzz target's entry point). Error messages start with
// "PCD: " instead of the file name.
PcdInfo parse_pcd(const std::uint8_t* data, std::size_t size, cloud::PointCloud& out);

// Writes the view as FIELDS x y z, SIZE 4 4 4, TYPE F F F, COUNT 1 1 1, VIEWPOINT 0 0 0 1 0 0 0,
// keeping its width/height (a view with width 0 and height <= 1 is written as unorganized). NaN
// points are written as they are. Throws PcdError when the file cannot be written or the view's
// width * height is not its size.
void write_pcd(const std::string& path, cloud::CloudView cloud, PcdEncoding encoding);

// The bytes write_pcd would put in the file (for tests and callers that write elsewhere).
std::string format_pcd(cloud::CloudView cloud, PcdEncoding encoding);

// The same with a fourth field `label` (SIZE 4, TYPE U: PCL's pcl::PointXYZL, which pcl_viewer
// colours by label), labels[i] for point i.
void write_labeled_pcd(const std::string& path, cloud::CloudView cloud, const std::uint32_t* labels, PcdEncoding encoding);
std::string format_labeled_pcd(cloud::CloudView cloud, const std::uint32_t* labels, PcdEncoding encoding);

const char* to_string(PcdEncoding encoding);

}  // namespace stereonav::io
