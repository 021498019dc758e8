// The speckle filter of every allocation-free matcher: blobs of at most max_size pixels, connected
// 4-way through neighbours whose disparities differ by at most max_diff, become "no match". The
// same result as cv::filterSpeckles (a blob is a property of the image, not of the order it is
// found in), computed over horizontal runs with a union-find instead of a flood per pixel; buffers
// sized at init, no allocation per frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace stereonav::stereo {

class SpeckleFilter {
 public:
  // Init-time: room for a width x height image (worst case one run per pixel). Throws
  // std::invalid_argument for a size outside [1, 32767] per side.
  void init(int width, int height);
  // In place on a width x height CV_16S-style image (stride in elements). Pixels equal to
  // new_value are not part of any blob. Returns the number of pixels set to new_value.
  long long apply(std::int16_t* image, std::size_t stride, std::int16_t new_value, int max_size, int max_diff);
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int find(int run);
  void join(int a, int b);

  int width_ = 0, height_ = 0;
  std::vector<std::int32_t> parent_;    // per run: its parent in the union-find (a root: itself)
  std::vector<std::int32_t> size_;      // per root run: pixels in its blob so far
  std::vector<std::uint16_t> x0_, x1_;  // per run: its columns [x0, x1)
  std::vector<std::int32_t> row_runs_;  // per row: its first run; one more entry for the end
  std::vector<std::int32_t> ids_[2];    // the run of each pixel of the current and previous row; -1 none
};

}  // namespace stereonav::stereo
