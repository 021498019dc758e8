// The semi-global matcher's selection and clean-up: per pixel the winner, the uniqueness test and
// the sub-pixel parabola; the left-right check of a row; and the 3x3 median of the result.
#include <algorithm>
#include <cstdlib>

#include "sgm_kernels.h"
#include "stereonav/stereo/sgm_matcher.h"

namespace stereonav::stereo {
namespace {

// The median of nine values: Paeth's 19 compare-exchanges (Graphics Gems, "median of 9").
inline std::int16_t median9(std::int16_t p[9]) {
  auto op = [&](int a, int b) {
    const std::int16_t lo = std::min(p[a], p[b]), hi = std::max(p[a], p[b]);
    p[a] = lo;
    p[b] = hi;
  };
  op(1, 2); op(4, 5); op(7, 8); op(0, 1); op(3, 4); op(6, 7); op(1, 2); op(4, 5); op(7, 8);
  op(0, 3); op(5, 8); op(4, 7); op(3, 6); op(1, 4); op(2, 5); op(4, 7); op(4, 2); op(6, 4); op(4, 2);
  return p[4];
}

}  // namespace

// One pixel: the winner over d <= min(nd - 1, x), the uniqueness test, the parabola; and its
// offers to the right pixels x - d for the left-right check.
std::int16_t SgmMatcher::pick_pixel(const sgm::Kernels& k, int x, const std::int16_t* s, std::int16_t* rc,
                                    std::int16_t* rd) const {
  const int w = width_, nd = nd_, u = config_.uniqueness_ratio;
  const int dmax = std::min(nd - 1, x);
  // The right pixel x - d keeps the lowest sum offered along its diagonal (reversed index
  // w - 1 - (x - d), so d runs forward); ties keep the first offer (the rightmost left pixel).
  const sgm::Pick p = k.pick(s, dmax + 1, u, rc + (w - 1 - x), rd + (w - 1 - x));
  const int best = p.best, bd = p.bd;
  bool ok = bd < dmax;  // at the end of the range the true disparity may lie beyond it
  if (ok && u > 0) {
    // Rivals: d with S(d) * (100 - u) < best * 100, other than the best and its two neighbours.
    const int thr = sgm::rival_max(best, u);
    int rivals = p.rivals;
    for (int d = std::max(bd - 1, 0); d <= bd + 1; ++d) rivals -= s[d] <= thr ? 1 : 0;  // bd + 1 <= dmax
    ok = rivals == 0;
  }
  if (!ok) return kNoMatch;
  int sub16 = 0;
  if (bd > 0) {  // parabola through the best and its neighbours
    const int cm = s[bd - 1], cp = s[bd + 1];
    const int denom = cm + cp - 2 * best;
    if (denom > 0) sub16 = (8 * (cm - cp) + (cm > cp ? denom / 2 : -denom / 2)) / denom;
  }
  return static_cast<std::int16_t>(bd * 16 + sub16);
}

// A left match at d survives only if right pixel x - d, matched the other way, points back within
// disp12_max_diff.
void SgmMatcher::check_left_right(const std::int16_t* rd, std::int16_t* dst) const {
  const int w = width_, lr = config_.disp12_max_diff;
  if (lr < 0) return;
  for (int x = 0; x < w; ++x) {
    if (dst[x] == kNoMatch) continue;
    const int d = (dst[x] + 8) >> 4;
    const int back = x - d >= 0 ? rd[w - 1 - (x - d)] : -1;
    if (back < 0 || std::abs(back - d) > lr) dst[x] = kNoMatch;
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
