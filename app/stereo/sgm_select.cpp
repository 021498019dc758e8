// The semi-global matcher's selection and clean-up: per pixel the winner, the uniqueness test and
// the sub-pixel parabola; the left-right check of a row; and the 3x3 median of the result.
#include <algorithm>
#include <cstdlib>

#include "sgm_kernels.h"
#include "stereonav/stereo/sgm_matcher.h"

namespace stereonav::stereo {
using sgm_pixel::median9;  // Paeth's network, shared with the GPU (sgm_pixel.h)

// One pixel: the winner over d <= min(nd - 1, x), the uniqueness test, the parabola; and its
// offers to the right pixels x - d for the left-right check.
std::int16_t SgmMatcher::pick_pixel(const sgm::Kernels& k, int x, const std::int16_t* s, std::int16_t* rc,
                                    std::int16_t* rd) const {
  const int w = width_, nd = nd_, u = config_.uniqueness_ratio;
  const int dmax = std::min(nd - 1, x);
  // The right pixel x - d keeps the lowest sum offered along its diagonal (reversed index
  // w - 1 - (x - d), so d runs forward); ties keep the first offer (the rightmost left pixel).
  const sgm::Pick p = k.pick(s, dmax + 1, u, rc + (w - 1 - x), rd + (w - 1 - x));
  return sgm_pixel::select_disparity(s, sgm_pixel::SumScan{p.best, p.bd, p.rivals}, dmax, u);
}

// A left match at d survives only if right pixel x - d, matched the other way, points back within
// disp12_max_diff.
void SgmMatcher::check_left_right(const std::int16_t* rd, std::int16_t* dst) const {
  const int w = width_, lr = config_.disp12_max_diff;
  if (lr < 0) return;
  for (int x = 0; x < w; ++x) {
    if (dst[x] == kNoMatch) continue;
    const int d = sgm_pixel::lr_disparity(dst[x]);
    const int back = x - d >= 0 ? rd[w - 1 - (x - d)] : -1;
    if (!sgm_pixel::lr_consistent(d, back, lr)) dst[x] = kNoMatch;
  }
}

void SgmMatcher::median_rows(int part) {
  const int w = width_, h = height_;
  for (int y = part; y < h; y += threads_) {
    const std::int16_t* r[3];
    for (int k = 0; k < 3; ++k) r[k] = raw_.data() + static_cast<std::size_t>(std::clamp(y + k - 1, 0, h - 1)) * w;
    std::int16_t* o = out_ + static_cast<std::size_t>(y) * out_stride_;
    for (int x : {0, w - 1}) {  // the edge columns repeat their pixel
      const int xl = std::max(x - 1, 0), xr = std::min(x + 1, w - 1);
      std::int16_t p[9] = {r[0][xl], r[0][x], r[0][xr], r[1][xl], r[1][x], r[1][xr], r[2][xl], r[2][x], r[2][xr]};
      o[x] = median9(p);
    }
    // Interior: the same network, written so the compiler runs it on vectors of pixels.
    const std::int16_t *a = r[0], *b = r[1], *c = r[2];
    for (int x = 1; x < w - 1; ++x) {
      std::int16_t p[9] = {a[x - 1], a[x], a[x + 1], b[x - 1], b[x], b[x + 1], c[x - 1], c[x], c[x + 1]};
      o[x] = median9(p);
    }
  }
}

}  // namespace stereonav::stereo
