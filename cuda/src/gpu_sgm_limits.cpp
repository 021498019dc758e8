// GpuSgm's sizing and refusals: plain C++, built with and without CUDA (the stub reports the same
// refusals and sizes, so the host tests check them everywhere).
#include <string>

#include "stereonav/cuda/gpu_sgm.h"

namespace stereonav::cuda {
namespace {

std::string mib(std::size_t bytes) { return std::to_string((bytes + (std::size_t{1} << 20) - 1) >> 20) + " MiB"; }
std::string num(long long v) { return std::to_string(v); }

}  // namespace

std::size_t GpuSgm::host_bytes(int width, int height) {
  const std::size_t n = static_cast<std::size_t>(width > 0 ? width : 0) * static_cast<std::size_t>(height > 0 ? height : 0);
  return 2 * n + 2 * n;  // pinned: both views (bytes), the result (int16)
}

std::size_t GpuSgm::device_bytes(const GpuSgmConfig& c, int width, int height) {
  const std::size_t n = static_cast<std::size_t>(width > 0 ? width : 0) * static_cast<std::size_t>(height > 0 ? height : 0);
  const std::size_t nd = static_cast<std::size_t>(c.num_disparities > 0 ? c.num_disparities : 0);
  return 2 * n              // both views
         + 2 * 4 * n        // both census images
         + n * nd           // cost volume (bytes)
         + n * nd * 2       // sums of the paths (int16)
         + 3 * 2 * n        // right disparities, the result before and after the median (int16)
         + 256 * 2;         // P2 by |dI|
}

std::string GpuSgm::refusal(const GpuSgmConfig& c, int width, int height) {
  const int nd = c.num_disparities;
  if (nd < 2 || nd > 512) return "gpu sgm: num_disparities must be in [2, 512], got " + num(nd);
  if (width < 16 || height < 8 || width < nd || width > 32767 || height > 32767) {
    return "gpu sgm: image " + num(width) + "x" + num(height) + " refused: needs 16 <= width < 32768, width >= " +
           "num_disparities (" + num(nd) + "), 8 <= height < 32768";
  }
  if (c.paths != 4 && c.paths != 5 && c.paths != 8) return "gpu sgm: paths must be 4, 5 or 8, got " + num(c.paths);
  if (c.p1 < 0 || c.p2 <= c.p1 || c.p2 > stereo::sgm_pixel::kMaxP2) {
    return "gpu sgm: penalties must satisfy 0 <= p1 < p2 <= " + num(stereo::sgm_pixel::kMaxP2) + " (a path value is a byte), got p1 " +
           num(c.p1) + ", p2 " + num(c.p2);
  }
  if (c.p2_gradient_k < 0 || c.p2_gradient_k > 255) return "gpu sgm: p2_gradient_k must be in [0, 255], got " + num(c.p2_gradient_k);
  if (c.uniqueness_ratio < 0 || c.uniqueness_ratio > 99) {
    return "gpu sgm: uniqueness_ratio must be in [0, 99] percent, got " + num(c.uniqueness_ratio);
  }
  const std::size_t need = device_bytes(c, width, height);
  if (need > c.max_device_bytes) {
    const std::size_t volume = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * static_cast<std::size_t>(nd);
    return "gpu sgm: " + num(width) + "x" + num(height) + " with " + num(nd) + " disparities needs " + mib(need) +
           " of device memory (cost volume " + mib(volume) + ", sums " + mib(2 * volume) + "), more than max_device_bytes " +
           mib(c.max_device_bytes);
  }
  return "";
}

}  // namespace stereonav::cuda
