// The semi-global matcher's per-frame passes over the cost volume: the census of both views, the
// upward pass (paths from below into the volume, columns split over the threads) and the row pass
// (paths from above and along the row, blocks of rows pipelined over the threads), which hands every
// pixel's complete sums to pick_pixel (sgm_select.cpp).
#include <algorithm>
#include <cstdlib>
#include <mutex>

#include "sgm_kernels.h"
#include "sgm_layout.h"
#include "stereonav/stereo/sgm_matcher.h"

namespace stereonav::stereo {

const sgm::Kernels& SgmMatcher::kernels() const {
  static_assert(kPad8 == sgm::kPadBytes && kBlock8 == sgm::kRowBlock && sgm::kSlotOff == 8);
  switch (simd_) {
    case SgmSimd::kSse2: return *sgm::sse2_kernels();
    case SgmSimd::kAvx2: return *sgm::avx2_kernels();
    case SgmSimd::kAvx512: return *sgm::avx512_kernels();
    case SgmSimd::kNeon: return *sgm::neon_kernels();
    default: return sgm::scalar_kernels();
  }
}

sgm::CensusRow SgmMatcher::census_at(int y) const {
  const std::size_t at = static_cast<std::size_t>(y) * width_, ps = plane_stride();
  sgm::CensusRow row{census_l_.data() + at, census_r_.data() + at, {nullptr, nullptr, nullptr, nullptr}, planes_, width_};
  for (int k = 0; k < planes_; ++k) row.rrev[k] = census_rrev_.data() + (static_cast<std::size_t>(k) * height_ + y) * ps;
  return row;
}

void SgmMatcher::census_rows(int part) {
  const int w = width_, h = height_, pw = w + 2 * sgm::kPad;
  for (int eye = 0; eye < 2; ++eye) {
    const std::uint8_t* src = eye == 0 ? left_ : right_;
    const std::size_t stride = eye == 0 ? left_stride_ : right_stride_;
    for (int y = part; y < h; y += threads_) {
      const std::uint8_t* s = src + static_cast<std::size_t>(y) * stride;
      std::uint8_t* p = pad_.data() + (static_cast<std::size_t>(eye) * h + y) * pw;
      std::fill(p, p + sgm::kPad, s[0]);
      std::copy(s, s + w, p + sgm::kPad);
      std::fill(p + sgm::kPad + w, p + pw, s[w - 1]);
    }
  }
  barrier();  // every padded row is written before any census reads its neighbours
  for (int eye = 0; eye < 2; ++eye) {
    std::uint32_t* dst = eye == 0 ? census_l_.data() : census_r_.data();
    for (int y = part; y < h; y += threads_) {
      const std::uint8_t* rows[7];
      for (int k = 0; k < 7; ++k) {
        const int yy = std::clamp(y + k - 3, 0, h - 1);
        rows[k] = pad_.data() + (static_cast<std::size_t>(eye) * h + yy) * pw + sgm::kPad;
      }
      sgm::census_row(rows, w, config_.census, dst + static_cast<std::size_t>(y) * w);
    }
  }
  // The right census in reversed byte planes (sgm::CensusRow), for the SIMD cost kernels.
  const std::size_t ps = plane_stride();
  for (int y = part; y < h; y += threads_) {
    const std::uint32_t* r = census_r_.data() + static_cast<std::size_t>(y) * w;
    for (int k = 0; k < planes_; ++k) {
      std::uint8_t* out = census_rrev_.data() + (static_cast<std::size_t>(k) * h + y) * ps + (w - 1);
      const int shift = 8 * k;
      for (int x = 0; x < w; ++x) out[-x] = static_cast<std::uint8_t>(r[x] >> shift);
    }
  }
}

// Paths from below, their sum into the volume. Direction k reads its predecessor at column
// x + kOff[k] of the row below (k = 1, 2: diagonals, 8 paths).
static constexpr int kOff[3] = {0, -1, 1};

void SgmMatcher::up_pass(int part) {
  const int w = width_, h = height_, nd = nd_, ds = dstride_;
  const int dirs = config_.paths == 8 ? 3 : 1;
  const int x0 = static_cast<int>(static_cast<long long>(w) * part / threads_);
  const int x1 = static_cast<int>(static_cast<long long>(w) * (part + 1) / threads_);
  const sgm::Kernels& k = kernels();
  std::uint8_t* cost = cost_.data() + static_cast<std::size_t>(part) * sgm::kRowBlock * w * nd;
  const std::uint8_t* zero = zero_path_.data() + sgm::kSlotOff;
  auto slot = [&](int parity, int dir, int x) {
    return vbuf_.data() + ((static_cast<std::size_t>(parity) * 3 + dir) * w + x) * ds + sgm::kSlotOff;
  };
  auto vmin = [&](int parity, int dir, int x) -> std::int16_t& {
    return vmin_[(static_cast<std::size_t>(parity) * 3 + dir) * w + x];
  };
  for (int i = 0; i < h; ++i) {
    const int y = h - 1 - i, yp = y + 1;
    const int cur = i & 1, prev = cur ^ 1;
    if (x0 < x1) {
      k.cost_row(census_at(y), x0, x1, nd, cost);
    }
    const std::uint8_t* row = left_ + static_cast<std::size_t>(y) * left_stride_;
    const std::uint8_t* prow = i > 0 ? left_ + static_cast<std::size_t>(yp) * left_stride_ : row;
    for (int x = x0; x < x1; ++x) {
      std::int16_t* acc = volume_.data() + (static_cast<std::size_t>(y) * w + x) * nd;
      const std::uint8_t* c = cost + static_cast<std::size_t>(x - x0) * nd;
      for (int dir = 0; dir < dirs; ++dir) {
        const int xp = x + kOff[dir];
        const bool start = i == 0 || xp < 0 || xp >= w;
        const std::uint8_t* lp = start ? zero : slot(prev, dir, xp);
        const int min_prev = start ? 0 : vmin(prev, dir, xp);
        const int p2 = start ? config_.p2 : p2_lut_[static_cast<std::size_t>(std::abs(row[x] - prow[xp]))];
        vmin(cur, dir, x) = static_cast<std::int16_t>(
            k.step(lp, c, slot(cur, dir, x), dir == 0 ? zeros_.data() : acc, acc, nd, config_.p1, p2, min_prev));
      }
    }
    if (dirs > 1) barrier();  // the diagonals of the next row read this row's neighbour columns
  }
}

void SgmMatcher::row_pass(int part) {
  const int w = width_, h = height_, nd = nd_, ds = dstride_;
  const int dirs = config_.paths == 8 ? 3 : 1;
  const sgm::Kernels& k = kernels();
  const std::size_t block = static_cast<std::size_t>(sgm::kRowBlock) * w * nd;
  std::uint8_t* costs = cost_.data() + static_cast<std::size_t>(part) * block;
  std::int16_t* sums_block = sums_.data() + static_cast<std::size_t>(part) * block;
  std::uint8_t* hb = hb_slot(part, 0);  // four slots: two ping-pong pairs
  std::int16_t* rc = right_cost(part, 0);
  std::int16_t* rd = right_disp(part, 0);
  const std::uint8_t* zero = zero_path_.data() + sgm::kSlotOff;
  std::int16_t* dst_base = config_.median ? raw_.data() : out_;
  const std::size_t dst_stride = config_.median ? static_cast<std::size_t>(w) : out_stride_;
  auto slot = [&](int parity, int dir, int x) {
    return vbuf_.data() + ((static_cast<std::size_t>(parity) * 3 + dir) * w + x) * ds + sgm::kSlotOff;
  };
  auto vmin = [&](int parity, int dir, int x) -> std::int16_t& {
    return vmin_[(static_cast<std::size_t>(parity) * 3 + dir) * w + x];
  };
  const std::size_t row_elems = static_cast<std::size_t>(w) * nd;
  for (int y0 = part * sgm::kRowBlock; y0 < h; y0 += threads_ * sgm::kRowBlock) {
    const int y1 = std::min(y0 + sgm::kRowBlock, h);
    // Paths from above: the previous block's last row must be complete (two row slots: row y + 1
    // overwrites y - 1's only after the block holding y has published, i.e. finished reading them).
    if (threads_ > 1 && y0 > 0) wait_rows_down(y0);
    for (int y = y0; y < y1; ++y) {
      std::uint8_t* cost = costs + static_cast<std::size_t>(y - y0) * row_elems;
      std::int16_t* sums = sums_block + static_cast<std::size_t>(y - y0) * row_elems;
      k.cost_row(census_at(y), 0, w, nd, cost);
      const std::uint8_t* row = left_ + static_cast<std::size_t>(y) * left_stride_;
      const std::uint8_t* prow = y > 0 ? left_ + static_cast<std::size_t>(y - 1) * left_stride_ : row;
      const std::int16_t* vol = volume_.data() + static_cast<std::size_t>(y) * row_elems;
      const int cur = y & 1, prev = cur ^ 1;
      for (int x = 0; x < w; ++x) {
        std::int16_t* s = sums + static_cast<std::size_t>(x) * nd;
        const std::uint8_t* c = cost + static_cast<std::size_t>(x) * nd;
        for (int dir = 0; dir < dirs; ++dir) {
          const int xp = x + kOff[dir];
          const bool start = y == 0 || xp < 0 || xp >= w;
          const std::uint8_t* lp = start ? zero : slot(prev, dir, xp);
          const int min_prev = start ? 0 : vmin(prev, dir, xp);
          const int p2 = start ? config_.p2 : p2_lut_[static_cast<std::size_t>(std::abs(row[x] - prow[xp]))];
          vmin(cur, dir, x) = static_cast<std::int16_t>(k.step(lp, c, slot(cur, dir, x),
                                                               dir == 0 ? vol + static_cast<std::size_t>(x) * nd : s,
                                                               s, nd, config_.p1, p2, min_prev));
        }
      }
    }
    if (threads_ > 1) publish_rows_down(y1);
    for (int y = y0; y < y1; ++y) {
      const std::uint8_t* cost = costs + static_cast<std::size_t>(y - y0) * row_elems;
      std::int16_t* sums = sums_block + static_cast<std::size_t>(y - y0) * row_elems;
      const std::uint8_t* row = left_ + static_cast<std::size_t>(y) * left_stride_;
      // Left to right, then right to left: the sums are complete.
      int min_prev = 0;
      for (int x = 0; x < w; ++x) {
        const std::uint8_t* lp = x == 0 ? zero : hb + static_cast<std::size_t>((x - 1) & 1) * ds;
        const int p2 = x == 0 ? config_.p2 : p2_lut_[static_cast<std::size_t>(std::abs(row[x] - row[x - 1]))];
        std::int16_t* s = sums + static_cast<std::size_t>(x) * nd;
        min_prev = k.step(lp, cost + static_cast<std::size_t>(x) * nd, hb + static_cast<std::size_t>(x & 1) * ds, s, s,
                          nd, config_.p1, p2, x == 0 ? 0 : min_prev);
      }
      // Right to left, each pixel's complete sums into a small scratch (stays in L1) and picked there.
      std::uint8_t* rl = hb + 2 * static_cast<std::size_t>(ds);
      std::int16_t* final_sums = pick_sums(part, 0);
      std::int16_t* dst = dst_base + static_cast<std::size_t>(y) * dst_stride;
      std::fill(rc, rc + w, std::int16_t{32767});
      std::fill(rd, rd + w, std::int16_t{-1});
      for (int x = w - 1; x >= 0; --x) {
        const bool start = x == w - 1;
        const std::uint8_t* lp = start ? zero : rl + static_cast<std::size_t>((x + 1) & 1) * ds;
        const int p2 = start ? config_.p2 : p2_lut_[static_cast<std::size_t>(std::abs(row[x] - row[x + 1]))];
        min_prev = k.step(lp, cost + static_cast<std::size_t>(x) * nd, rl + static_cast<std::size_t>(x & 1) * ds,
                          sums + static_cast<std::size_t>(x) * nd, final_sums, nd, config_.p1, p2, start ? 0 : min_prev);
        dst[x] = pick_pixel(k, x, final_sums, rc, rd);
      }
      check_left_right(rd, dst);
    }
  }
}

}  // namespace stereonav::stereo
