// The semi-global matcher on a CUDA GPU: the CPU SgmMatcher's algorithm (app/stereo, the reference;
// docs/stereo.md) as one kernel per stage, sharing its per-pixel rules (algo/stereo/sgm_pixel.h).
// Output: 1/16 px int16 disparity, sgm_pixel::kNoMatch (-16) where there is none, bit-identical to
// SgmMatcher::compute (which, like this, stops before the speckle filter: the caller runs
// the speckle filter on the CPU as for the CPU matcher). Host-only header: no CUDA types.
//
// init() makes every device buffer, the pinned host buffers and the stream, and runs one frame of
// zeros (so that lazily loaded kernels load then); compute() allocates nothing (docs/cuda.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "stereonav/algo/fixed/status.h"
#include "stereonav/algo/stereo/sgm_pixel.h"

namespace stereonav::cuda {

// The matcher's settings, the same fields and meanings as app's stereo::SgmConfig (whose CPU-only
// fields, threads and SIMD, have no counterpart here).
struct GpuSgmConfig {
  int num_disparities = 64;  // searched from 0, pixels; [2, 512]
  int paths = 4;             // 4, 5 or 8: SgmConfig::paths (sgm_pixel::path_direction)
  stereo::sgm_pixel::CensusWindow census = stereo::sgm_pixel::CensusWindow::k5x5;
  int p1 = 10, p2 = 120;     // 0 <= p1 < p2 <= sgm_pixel::kMaxP2 (223)
  int p2_gradient_k = 16;    // [0, 255]; 0 = P2 not adapted
  int uniqueness_ratio = 5;  // percent, [0, 99]
  int disp12_max_diff = 1;   // left-right check, pixels; < 0 = off
  bool median = true;        // 3x3 median
  // The most device memory init() accepts (bytes); larger sizes are refused with the numbers.
  std::size_t max_device_bytes = std::size_t{1} << 30;
};

class GpuSgm {
 public:
  GpuSgm();
  ~GpuSgm();
  GpuSgm(const GpuSgm&) = delete;
  GpuSgm& operator=(const GpuSgm&) = delete;

  // Device memory init() allocates for this configuration and size, bytes (exactly: the sum of its
  // buffers); pinned host memory is host_bytes().
  static std::size_t device_bytes(const GpuSgmConfig& c, int width, int height);
  static std::size_t host_bytes(int width, int height);
  // Why `c` at width x height cannot run (the rule and the numbers), or "" when it can. The same
  // limits as the CPU matcher, plus max_device_bytes. Needs no device.
  static std::string refusal(const GpuSgmConfig& c, int width, int height);

  // Init-time. False, with error() saying why, for a refusal(), a build without CUDA, no device or a
  // CUDA error (e.g. out of device memory); then compute() returns kInvalidArgument.
  bool init(const GpuSgmConfig& c, int width, int height);
  bool ready() const;
  const std::string& error() const;
  const GpuSgmConfig& config() const;

  // Rectified Mono8 views of the init size (strides in bytes) -> disparity in 1/16 px into `out`
  // (`out_stride` in elements). Synchronous; never allocates. kInvalidArgument when not ready or
  // given null pointers or short strides. A CUDA failure while computing makes ready() false
  // (error() names it) and returns kInvalidArgument too.
  Status compute(const std::uint8_t* left, std::size_t left_stride, const std::uint8_t* right,
                 std::size_t right_stride, std::int16_t* out, std::size_t out_stride);

  // GPU time of the last compute(), milliseconds (events around the kernels, copies included).
  float last_device_ms() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stereonav::cuda
