// The 4- and 5-path matchers' passes, every path kept in bytes: the upward pass (4 paths) writes the
// path from below straight into a byte volume, the row pass keeps a block's paths from above and a
// row's left-to-right path as bytes, and the right-to-left step adds them into the pixel's int16
// sums (sgm_kernels.h: step8, finish). Same values as summing into int16 along the way
// (sgm_paths.cpp, used for 8 paths), with a third of the memory traffic: the volume is read once
// and written once as bytes, and no int16 row of sums goes to memory. With 5 paths (down and the
// two downward diagonals instead of up) there is no volume and no upward pass at all.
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

// Row y along the paths from above (thread part computes it): each reads row y - 1's path at the
// same column (down), at x - 1 (from the upper left) or at x + 1 (from the upper right); the top
// row, and a diagonal's first column, start the path (zero vector, minimum 0, P2 itself). In chunks
// of columns, each published when done and each waiting only for the chunk above (and one column
// more): the rows' steps run side by side, a chunk apart, instead of one row after the other.
void SgmMatcher::down_steps(int part, int y, const std::uint8_t* cost) {
  constexpr int kChunk = 64;
  const int w = width_, nd = nd_;
  const sgm::Kernels& k = kernels();
  const std::size_t snd = static_cast<std::size_t>(nd);
  const std::uint8_t* zero = zero_path_.data() + sgm::kSlotOff;
  const std::uint8_t* row = left_ + static_cast<std::size_t>(y) * left_stride_;
  const std::int16_t* lut = p2_lut_.data();
  const int p1 = config_.p1;
  const bool publish = threads_ > 1;
  if (y == 0) {
    for (int dir = 0; dir < down_dirs_; ++dir) {
      k.step8_columns(zero, 0, cost, down_bytes(y, 0, dir), zeros_.data(), down_min(y, dir), row, row, lut, w, nd, p1);
    }
    if (publish) publish_down(part, y, w);
    return;
  }
  const int yp = y - 1;
  const bool wait = publish && (yp / sgm::kRowBlock) % threads_ != part;  // row y - 1 is another thread's
  const std::uint8_t* prow = left_ + static_cast<std::size_t>(yp) * left_stride_;
  auto at = [&](int x) { return static_cast<std::size_t>(x) * snd; };
  for (int x0 = 0; x0 < w; x0 += kChunk) {
    const int x1 = std::min(w, x0 + kChunk);
    if (wait) wait_down(yp, std::min(w, x1 + 1));
    k.step8_columns(down_bytes(yp, x0), snd, cost + at(x0), down_bytes(y, x0), down_min(yp) + x0, down_min(y) + x0,
                    row + x0, prow + x0, lut, x1 - x0, nd, p1);
    if (down_dirs_ > 1) {
      // From the upper left: x = 0 starts it, x >= 1 reads x - 1.
      int a = x0;
      if (a == 0) {
        k.step8_columns(zero, 0, cost, down_bytes(y, 0, 1), zeros_.data(), down_min(y, 1), row, row, lut, 1, nd, p1);
        a = 1;
      }
      if (a < x1) {
        k.step8_columns(down_bytes(yp, a - 1, 1), snd, cost + at(a), down_bytes(y, a, 1), down_min(yp, 1) + (a - 1),
                        down_min(y, 1) + a, row + a, prow + (a - 1), lut, x1 - a, nd, p1);
      }
      // From the upper right: x <= w - 2 reads x + 1, x = w - 1 starts it.
      const int b = x1 == w ? w - 1 : x1;
      if (x0 < b) {
        k.step8_columns(down_bytes(yp, x0 + 1, 2), snd, cost + at(x0), down_bytes(y, x0, 2), down_min(yp, 2) + (x0 + 1),
                        down_min(y, 2) + x0, row + x0, prow + (x0 + 1), lut, b - x0, nd, p1);
      }
      if (x1 == w) {
        k.step8_columns(zero, 0, cost + at(w - 1), down_bytes(y, w - 1, 2), zeros_.data(), down_min(y, 2) + (w - 1),
                        row + (w - 1), row + (w - 1), lut, 1, nd, p1);
      }
    }
    if (publish) publish_down(part, y, x1);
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
  const bool five = config_.paths == 5;
  for (int y0 = part * sgm::kRowBlock; y0 < h; y0 += threads_ * sgm::kRowBlock) {
    const int n = std::min(sgm::kRowBlock, h - y0);
    // The paths from above of row y0 read the row above (another thread's buffer, down_steps waits
    // for it chunk by chunk). That thread overwrites its buffer only in its next block, whose steps
    // wait for this block's.
    for (int r = 0; r < n; ++r) {
      std::uint8_t* cost = costs + static_cast<std::size_t>(r) * row_elems;
      k.cost_row(census_at(y0 + r), 0, w, nd, cost);
      down_steps(part, y0 + r, cost);
    }
    const std::uint8_t* row[sgm::kRowBlock];
    std::uint8_t* rl[sgm::kRowBlock];
    std::int16_t *rc[sgm::kRowBlock], *rd[sgm::kRowBlock], *sums[sgm::kRowBlock], *dst[sgm::kRowBlock];
    int min_prev[sgm::kRowBlock];
    const std::uint8_t *dn0[sgm::kRowBlock], *dn1[sgm::kRowBlock], *dn2[sgm::kRowBlock];  // the paths from above
    for (int r = 0; r < n; ++r) {
      dn0[r] = down_bytes(y0 + r, 0);
      dn1[r] = five ? down_bytes(y0 + r, 0, 1) : nullptr;
      dn2[r] = five ? down_bytes(y0 + r, 0, 2) : nullptr;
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
                               rl[r] + static_cast<std::size_t>(x & 1) * ds,
                               five ? dn1[r] + at : volume_bytes(y0 + r, x), dn0[r] + at, lr_row(part, r) + at,
                               five ? dn2[r] + at : nullptr, sums[r], nd,
                               config_.p1, p2, start ? 0 : min_prev[r]);
        dst[r][x] = pick_pixel(k, x, sums[r], rc[r], rd[r]);
      }
    }
    for (int r = 0; r < n; ++r) check_left_right(rd[r], dst[r]);
  }
}

}  // namespace stereonav::stereo
