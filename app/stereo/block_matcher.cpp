// Allocation-free block matching (see block_matcher.h).
#include "stereonav/stereo/block_matcher.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

// Hot loops get an AVX2 clone on x86-64 (chosen at load time by the CPU); elsewhere the default
// build (SSE2 here, NEON on aarch64) is used.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define STEREONAV_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define STEREONAV_SIMD_CLONES
#endif

namespace stereonav::stereo {
namespace {

// x-Sobel, clipped to [-cap, cap] and shifted to [0, 2 cap] (StereoBM's PREFILTER_XSOBEL). Rows
// outside the image repeat the edge row; the first and last columns have no gradient (cap).
void prefilter_row(const std::uint8_t* above, const std::uint8_t* row, const std::uint8_t* below, int width, int cap,
                   std::uint8_t* out, bool reverse) {
  for (int x = 0; x < width; ++x) {
    int v = cap;
    if (x > 0 && x + 1 < width) {
      const int g = (above[x + 1] - above[x - 1]) + 2 * (row[x + 1] - row[x - 1]) + (below[x + 1] - below[x - 1]);
      v = std::clamp(g, -cap, cap) + cap;
    }
    out[reverse ? width - 1 - x : x] = static_cast<std::uint8_t>(v);
  }
}

void prefilter(const std::uint8_t* src, std::size_t stride, int width, int height, int cap, std::uint8_t* dst,
               bool reverse) {
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* above = src + static_cast<std::size_t>(std::max(y - 1, 0)) * stride;
    const std::uint8_t* below = src + static_cast<std::size_t>(std::min(y + 1, height - 1)) * stride;
    prefilter_row(above, src + static_cast<std::size_t>(y) * stride, below, width, cap,
                  dst + static_cast<std::size_t>(y) * width, reverse);
  }
}

// columns[d] += |l_add - r_add[d]| - |l_sub - r_sub[d]| (sign = +1), or the add term only.
STEREONAV_SIMD_CLONES
void update_column(std::int16_t* __restrict columns, int nd, std::int16_t l_add, const std::uint8_t* __restrict r_add,
                   std::int16_t l_sub, const std::uint8_t* __restrict r_sub) {
  for (int d = 0; d < nd; ++d) {
    const auto a = static_cast<std::int16_t>(l_add - r_add[d]);
    const auto s = static_cast<std::int16_t>(l_sub - r_sub[d]);
    columns[d] = static_cast<std::int16_t>(columns[d] + (a < 0 ? -a : a) - (s < 0 ? -s : s));
  }
}

STEREONAV_SIMD_CLONES
void slide(std::int16_t* __restrict cost, const std::int16_t* __restrict add, const std::int16_t* __restrict sub, int nd) {
  for (int d = 0; d < nd; ++d) cost[d] = static_cast<std::int16_t>(cost[d] + add[d] - sub[d]);
}

// The window's best disparity in 1/16 pixel, or kNoMatch when it is not unique enough or lies at
// the end of the search range.
STEREONAV_SIMD_CLONES
std::int16_t pick(const std::int16_t* __restrict cost, int nd, int uniqueness) {
  std::int16_t best = 32767;
  for (int d = 0; d < nd; ++d) best = std::min(best, cost[d]);
  int bd = 127;
  for (int d = 0; d < nd; ++d) bd = std::min(bd, cost[d] == best ? d : 127);
  if (bd >= nd - 1) return BlockMatcher::kNoMatch;  // the true disparity may lie beyond the range
  if (uniqueness > 0) {
    const int thresh = best + best * uniqueness / 100;
    int rivals = 0;
    for (int d = 0; d < nd; ++d) rivals += cost[d] <= thresh ? 1 : 0;
    // The best and its two neighbours do not count as rivals.
    rivals -= 1 + (bd > 0 && cost[bd - 1] <= thresh ? 1 : 0) + (cost[bd + 1] <= thresh ? 1 : 0);
    if (rivals > 0) return BlockMatcher::kNoMatch;
  }
  int sub16 = 0;
  if (bd > 0) {  // parabola through the best and its neighbours
    const int cm = cost[bd - 1], cp = cost[bd + 1];
    const int denom = cm + cp - 2 * best;
    if (denom > 0) sub16 = (8 * (cm - cp) + (cm > cp ? denom / 2 : -denom / 2)) / denom;
  }
  return static_cast<std::int16_t>(bd * 16 + sub16);
}

// Left-right check: the window at left x offers right column x - d the cost cost[d]; rc/rd hold,
// per right column (reversed, so d runs forward), the lowest cost offered and its disparity.
STEREONAV_SIMD_CLONES
void offer_right(std::int16_t* __restrict rc, std::int16_t* __restrict rd, const std::int16_t* __restrict cost, int nd) {
  for (int d = 0; d < nd; ++d) {
    const bool better = cost[d] < rc[d];
    rd[d] = better ? static_cast<std::int16_t>(d) : rd[d];
    rc[d] = better ? cost[d] : rc[d];
  }
}

}  // namespace

BlockMatcher::~BlockMatcher() { stop_worker(); }

void BlockMatcher::stop_worker() {
  if (!worker_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  changed_.notify_all();
  worker_.join();
  quit_ = false;
  worker_started_ = false;
}

void BlockMatcher::init(const BlockMatcherConfig& c, int width, int height) {
  stop_worker();
  const int nd = c.num_disparities, b = c.block_size;
  if (nd <= 0 || nd % 16 != 0 || nd > 256) throw std::invalid_argument("block matcher: num_disparities must be a multiple of 16 in [16, 256]");
  if (b < 3 || b % 2 == 0) throw std::invalid_argument("block matcher: block_size must be odd and >= 3");
  if (c.prefilter_cap < 1 || c.prefilter_cap > 63) throw std::invalid_argument("block matcher: prefilter_cap must be in [1, 63]");
  if (b * b * 2 * c.prefilter_cap > 32767) {
    throw std::invalid_argument("block matcher: block_size^2 * 2 * prefilter_cap must fit 16 bits (<= 32767)");
  }
  if (c.threads != 1 && c.threads != 2) throw std::invalid_argument("block matcher: threads must be 1 or 2");
  if (width < nd + b || height < b) throw std::invalid_argument("block matcher: image smaller than the search window");
  config_ = c;
  width_ = width;
  height_ = height;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  left_.assign(n, 0);
  right_rev_.assign(n, 0);
  zeros_.assign(static_cast<std::size_t>(nd), 0);
  for (Band& band : bands_) {
    band.columns.assign(static_cast<std::size_t>(width) * nd, 0);
    band.texture.assign(static_cast<std::size_t>(width), 0);
    band.cost.assign(static_cast<std::size_t>(nd), 0);
    band.right_cost.assign(static_cast<std::size_t>(width), 0);
    band.right_disp.assign(static_cast<std::size_t>(width), 0);
  }
  split_row_ = c.threads == 2 ? height / 2 : height;
  if (c.threads == 2) {
    worker_ = std::thread([this] { worker_loop(); });
    // Wait until the worker runs: whatever a new thread allocates as it starts (its TLS, the
    // sanitizer's bookkeeping) then happens here, at init, not during the first frames.
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return worker_started_; });
  }
}

void BlockMatcher::prefilter_right() {
  prefilter(job_right_, job_right_stride_, width_, height_, config_.prefilter_cap, right_rev_.data(), true);
}

// The second thread: per frame, prefilter the right image, wait for the left one, match the lower
// band of rows.
void BlockMatcher::worker_loop() {
  std::uint64_t seen = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    worker_started_ = true;
  }
  changed_.notify_all();
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return quit_ || job_ != seen; });
      if (quit_) return;
      seen = job_;
    }
    prefilter_right();
    {
      std::unique_lock<std::mutex> lock(mutex_);
      right_ready_ = seen;
      changed_.notify_all();
      changed_.wait(lock, [&] { return left_ready_ == seen; });
    }
    match_rows(bands_[1], split_row_, height_, job_out_, job_out_stride_);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      finished_ = seen;
    }
    changed_.notify_all();
  }
}

void BlockMatcher::compute(const std::uint8_t* left, std::size_t left_stride, const std::uint8_t* right,
                           std::size_t right_stride, std::int16_t* out, std::size_t out_stride) {
  job_right_ = right;
  job_right_stride_ = right_stride;
  job_out_ = out;
  job_out_stride_ = out_stride;
  if (!worker_.joinable()) {
    prefilter(left, left_stride, width_, height_, config_.prefilter_cap, left_.data(), false);
    prefilter_right();
    match_rows(bands_[0], 0, height_, out, out_stride);
    return;
  }
  std::uint64_t frame = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    frame = ++job_;
  }
  changed_.notify_all();
  prefilter(left, left_stride, width_, height_, config_.prefilter_cap, left_.data(), false);
  {
    std::unique_lock<std::mutex> lock(mutex_);
    left_ready_ = frame;
    changed_.notify_all();
    changed_.wait(lock, [&] { return right_ready_ == frame; });
  }
  match_rows(bands_[0], 0, split_row_, out, out_stride);
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return finished_ == frame; });
}

void BlockMatcher::match_rows(Band& band, int y_begin, int y_end, std::int16_t* out, std::size_t out_stride) {
  const int nd = config_.num_disparities, h = config_.block_size / 2, w = width_, cap = config_.prefilter_cap;
  const int x_first = nd - 1;           // first column whose every disparity has a right pixel
  const int xs_begin = x_first + h, xs_end = w - h;  // window centres with a full window
  auto lrow = [&](int y) { return left_.data() + static_cast<std::size_t>(y) * w; };
  auto rrow = [&](int y, int x) { return right_rev_.data() + static_cast<std::size_t>(y) * w + (w - 1 - x); };
  auto col = [&](int x) { return band.columns.data() + static_cast<std::size_t>(x) * nd; };
  std::vector<std::int32_t>& texture = band.texture;
  std::vector<std::int16_t>& cost = band.cost;
  static const std::uint8_t kZeros[256] = {};  // a "row" that subtracts nothing (with l_sub = 0)

  for (int y = y_begin; y < y_end; ++y) {
    std::int16_t* o = out + static_cast<std::size_t>(y) * out_stride;
    if (y < h || y >= height_ - h) {
      std::fill(o, o + w, kNoMatch);
      continue;
    }
    if (y == std::max(y_begin, h)) {  // first window row of this band: sum 2h+1 rows afresh
      std::fill(band.columns.begin(), band.columns.end(), std::int16_t{0});
      std::fill(texture.begin(), texture.end(), 0);
      for (int r = y - h; r <= y + h; ++r) {
        const std::uint8_t* l = lrow(r);
        for (int x = x_first; x < w; ++x) update_column(col(x), nd, l[x], rrow(r, x), 0, kZeros);
        for (int x = 0; x < w; ++x) texture[x] += std::abs(l[x] - cap);
      }
    } else {
      const std::uint8_t* la = lrow(y + h);
      const std::uint8_t* ls = lrow(y - h - 1);
      for (int x = x_first; x < w; ++x) update_column(col(x), nd, la[x], rrow(y + h, x), ls[x], rrow(y - h - 1, x));
      for (int x = 0; x < w; ++x) texture[x] += std::abs(la[x] - cap) - std::abs(ls[x] - cap);
    }
    std::fill(o, o + std::min(xs_begin, w), kNoMatch);
    std::fill(o + std::max(xs_end, 0), o + w, kNoMatch);
    std::fill(cost.begin(), cost.end(), std::int16_t{0});
    int tex = 0;
    for (int x = xs_begin - h; x <= xs_begin + h; ++x) {
      slide(cost.data(), col(x), zeros_.data(), nd);
      tex += texture[x];
    }
    const bool lr = config_.disp12_max_diff >= 0;
    if (lr) {
      std::fill(band.right_cost.begin(), band.right_cost.end(), std::int16_t{32767});
      std::fill(band.right_disp.begin(), band.right_disp.end(), std::int16_t{-1});
    }
    for (int xs = xs_begin; xs < xs_end; ++xs) {
      if (xs > xs_begin) {
        slide(cost.data(), col(xs + h), col(xs - h - 1), nd);
        tex += texture[xs + h] - texture[xs - h - 1];
      }
      o[xs] = tex < config_.texture_threshold ? kNoMatch : pick(cost.data(), nd, config_.uniqueness_ratio);
      // Right columns xs - d, d = 0 .. nd-1, are reversed indices w-1-xs .. w-1-xs+nd-1 (< w: xs >= nd-1).
      if (lr) offer_right(band.right_cost.data() + (w - 1 - xs), band.right_disp.data() + (w - 1 - xs), cost.data(), nd);
    }
    if (lr) {
      for (int xs = xs_begin; xs < xs_end; ++xs) {
        if (o[xs] == kNoMatch) continue;
        const int d = (o[xs] + 8) >> 4;  // the integer disparity the sub-pixel fit started from
        const int back = band.right_disp[static_cast<std::size_t>(w - 1 - (xs - d))];
        if (back < 0 || std::abs(back - d) > config_.disp12_max_diff) o[xs] = kNoMatch;
      }
    }
  }
}

}  // namespace stereonav::stereo
