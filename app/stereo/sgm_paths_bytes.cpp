// The 4-path matcher's passes, every path kept in bytes: the upward pass writes the path from below
// straight into a byte volume, the row pass keeps a block's paths from above and a row's
// left-to-right path as bytes, and the right-to-left step adds the four into the pixel's int16 sums
// (sgm_kernels.h: step8, finish). Same values as summing into int16 along the way (sgm_paths.cpp,
// used for 8 paths), with a third of the memory traffic: the volume is read once and written once
// as bytes, and no int16 row of sums goes to memory.
#include <algorithm>
#include <cstdlib>
#include <mutex>

#include "sgm_kernels.h"
#include "sgm_layout.h"
#include "stereonav/stereo/sgm_matcher.h"

namespace stereonav::stereo {

void SgmMatcher::up_pass_bytes(int part) {
  const int w = width_, h = height_, nd = nd_;
  const int x0 = static_cast<int>(static_cast<long long>(w) * part / threads_);
  const int x1 = static_cast<int>(static_cast<long long>(w) * (part + 1) / threads_);
  if (x0 >= x1) return;
  const sgm::Kernels& k = kernels();
  std::uint8_t* cost = cost_.data() + static_cast<std::size_t>(part) * sgm::kRowBlock * w * nd;
  const std::uint8_t* zero = zero_path_.data() + sgm::kSlotOff;
  std::int16_t* mins[2] = {vmin_.data(), vmin_.data() + w};
  for (int i = 0; i < h; ++i) {
    const int y = h - 1 - i, yp = y + 1;
    std::int16_t* cur_min = mins[i & 1];
    const std::int16_t* prev_min = mins[(i & 1) ^ 1];
    k.cost_row(census_at(y), x0, x1, nd, cost);
    const std::uint8_t* row = left_ + static_cast<std::size_t>(y) * left_stride_;
    // The bottom row starts every path: the zero vector, minimum 0, and P2 itself (|dI| = 0).
    const bool start = i == 0;
    const std::uint8_t* prow = left_ + static_cast<std::size_t>(start ? y : yp) * left_stride_;
    k.step8_columns(start ? zero : volume_bytes(yp, x0), start ? 0 : static_cast<std::size_t>(nd), cost,
                    volume_bytes(y, x0), start ? zeros_.data() : prev_min + x0, cur_min + x0, row + x0, prow + x0,
                    p2_lut_.data(), x1 - x0, nd, config_.p1);
  }
}

void SgmMatcher::row_pass_bytes(int part) {
  const int w = width_, h = height_, nd = nd_;
  const sgm::Kernels& k = kernels();
  const std::size_t row_elems = static_cast<std::size_t>(w) * nd;
  std::uint8_t* costs = cost_.data() + static_cast<std::size_t>(part) * sgm::kRowBlock * row_elems;
  const std::uint8_t* zero = zero_path_.data() + sgm::kSlotOff;
  std::int16_t* dst_base = config_.median ? raw_.data() : out_;
  const std::size_t dst_stride = config_.median ? static_cast<std::size_t>(w) : out_stride_;
  const int prev_part = (part + threads_ - 1) % threads_;  // the thread of the block above
  for (int y0 = part * sgm::kRowBlock; y0 < h; y0 += threads_ * sgm::kRowBlock) {
    const int n = std::min(sgm::kRowBlock, h - y0);
    // The path from above of row y0 reads the block above's last row (its thread's buffer): wait
    // for it. That thread overwrites the buffer only after this block has published (its next
    // block waits for this one).
    if (threads_ > 1 && y0 > 0) wait_rows_down(y0);
    for (int r = 0; r < n; ++r) {
      const int y = y0 + r;
      std::uint8_t* cost = costs + static_cast<std::size_t>(r) * row_elems;
      k.cost_row(census_at(y), 0, w, nd, cost);
      const std::uint8_t* row = left_ + static_cast<std::size_t>(y) * left_stride_;
      const bool top = y == 0;  // starts every path (as the bottom row in the upward pass)
      const std::uint8_t* prow = top ? row : left_ + static_cast<std::size_t>(y - 1) * left_stride_;
      const int pp = r > 0 ? part : prev_part, pr = r > 0 ? r - 1 : sgm::kRowBlock - 1;
      k.step8_columns(top ? zero : down_bytes(pp, pr, 0), top ? 0 : static_cast<std::size_t>(nd), cost,
                      down_bytes(part, r, 0), top ? zeros_.data() : down_min(pp, pr), down_min(part, r), row, prow,
                      p2_lut_.data(), w, nd, config_.p1);
    }
    if (threads_ > 1) publish_rows_down(y0 + n);
    const std::uint8_t* row[sgm::kRowBlock];
    std::uint8_t* rl[sgm::kRowBlock];
    std::int16_t *rc[sgm::kRowBlock], *rd[sgm::kRowBlock], *sums[sgm::kRowBlock], *dst[sgm::kRowBlock];
    int min_prev[sgm::kRowBlock];
    for (int r = 0; r < n; ++r) {
      row[r] = left_ + static_cast<std::size_t>(y0 + r) * left_stride_;
      rl[r] = hb_slot(part, 2 * r);
      rc[r] = right_cost(part, r);
      rd[r] = right_disp(part, r);
      sums[r] = pick_sums(part, r);
      dst[r] = dst_base + static_cast<std::size_t>(y0 + r) * dst_stride;
      std::fill(rc[r], rc[r] + w, std::int16_t{32767});
      std::fill(rd[r], rd[r] + w, std::int16_t{-1});
      min_prev[r] = 0;
    }
    // The horizontal paths: each is a chain of dependent steps (a step needs the previous pixel's
    // minimum), so the block's rows run side by side, pixel by pixel, to keep the core busy.
    for (int x = 0; x < w; ++x) {  // left to right, into the rows' byte buffers
      for (int r = 0; r < n; ++r) {
        std::uint8_t* lr = lr_row(part, r);
        const bool first = x == 0;
        const int p2 = first ? config_.p2 : p2_lut_[static_cast<std::size_t>(std::abs(row[r][x] - row[r][x - 1]))];
        min_prev[r] = k.step8(first ? zero : lr + static_cast<std::size_t>(x - 1) * nd,
                              costs + static_cast<std::size_t>(r) * row_elems + static_cast<std::size_t>(x) * nd,
                              lr + static_cast<std::size_t>(x) * nd, nd, config_.p1, p2, first ? 0 : min_prev[r]);
      }
    }
    // Right to left (ping-pong in L1), each pixel's sums completed in a scratch where it is picked.
    const std::size_t ds = static_cast<std::size_t>(dstride_);
    for (int x = w - 1; x >= 0; --x) {
      const bool start = x == w - 1;
      for (int r = 0; r < n; ++r) {
        const std::uint8_t* lp = start ? zero : rl[r] + static_cast<std::size_t>((x + 1) & 1) * ds;
        const int p2 = start ? config_.p2 : p2_lut_[static_cast<std::size_t>(std::abs(row[r][x] - row[r][x + 1]))];
        const std::size_t at = static_cast<std::size_t>(x) * nd;
        min_prev[r] = k.finish(lp, costs + static_cast<std::size_t>(r) * row_elems + at,
                               rl[r] + static_cast<std::size_t>(x & 1) * ds, volume_bytes(y0 + r, x),
                               down_bytes(part, r, x), lr_row(part, r) + at, sums[r], nd, config_.p1, p2,
                               start ? 0 : min_prev[r]);
        dst[r][x] = pick_pixel(k, x, sums[r], rc[r], rd[r]);
      }
    }
    for (int r = 0; r < n; ++r) check_left_right(rd[r], dst[r]);
  }
}

}  // namespace stereonav::stereo
