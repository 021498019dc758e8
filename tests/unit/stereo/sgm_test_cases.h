// The semi-global matcher settings on which the GPU's decomposition is compared with the CPU matcher:
// on the host (test_sgm_pixel.cpp) and on a device (tests/gpu/test_gpu_sgm.cpp). Odd image sizes,
// disparity counts that are not multiples of 32, both census windows, 4 and 8 paths, and the
// selection's switches (median, uniqueness and the left-right check off or strict).
#pragma once

#include <vector>

#include "stereonav/stereo/sgm_matcher.h"

namespace stereonav::test {

// The CPU reference: scalar kernels, one thread.
inline stereo::SgmConfig sgm_case(int nd, int paths, stereo::SgmCensus census, bool median = true, int uniqueness = 5,
                                  int lr = 1) {
  stereo::SgmConfig c;
  c.num_disparities = nd;
  c.paths = paths;
  c.census = census;
  c.median = median;
  c.uniqueness_ratio = uniqueness;
  c.disp12_max_diff = lr;
  c.simd = stereo::SgmSimd::kScalar;
  c.threads = 1;
  return c;
}

struct SgmRoomCase {
  int width;  // of the rendered room (scaled_camera: height 9/16 of it)
  stereo::SgmConfig config;
};

inline std::vector<SgmRoomCase> sgm_room_cases() {
  using stereo::SgmCensus;
  return {{333, sgm_case(45, 4, SgmCensus::k5x5)},
          {333, sgm_case(45, 8, SgmCensus::kCs9x7)},
          {333, sgm_case(45, 5, SgmCensus::k5x5)},
          {320, sgm_case(32, 8, SgmCensus::k5x5, false, 0, -1)},
          {417, sgm_case(70, 4, SgmCensus::kCs9x7, true, 15, 0)}};
}

}  // namespace stereonav::test
