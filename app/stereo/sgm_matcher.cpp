// The semi-global matcher's passes and its thread pool (see sgm_matcher.h; inner loops in
// sgm_kernels_*.cpp).
//
// Per frame:
//   1. census (rows split over the threads): both views padded by 4 replicated pixels, then the
//      census of every pixel;
//   2. upward pass (columns split): paths arriving from below (and the two lower diagonals with
//      8 paths), their sum stored in the volume (width x height x disparities, int16);
//   3. row pass (blocks of 8 rows interleaved over the threads, top to bottom): the paths from
//      above (a block waits until the previous block's are done: a pipeline, the rest of a block
//      overlaps the next block's),
//      plus the volume, plus the left-to-right and right-to-left paths give every path's sum for
//      the row in a per-thread buffer (the last path's step writes each pixel's complete sums to
//      a scratch in L1, where they are picked); then per pixel the winner, uniqueness, sub-pixel
//      fit, and the left-right check over the same sums;
//   4. 3x3 median (rows split).
// Each column in 2 and each row in 1, 3, 4 is computed by one thread, in a fixed order, so the
// result is the same for any number of threads. With 8 paths the diagonals of the upward pass read
// the neighbouring columns of the previous row: the threads meet at a barrier after every row.
// The volume is written once and read once per frame (memory traffic is what limits this).
#include "stereonav/stereo/sgm_matcher.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "sgm_kernels.h"

namespace stereonav::stereo {
namespace {

constexpr int kPad = 4;      // census half-width
constexpr int kSlotOff = 8;  // a path buffer slot: [sentinel at 7][nd values from 8][sentinel at 8 + nd]
// Row pass: rows handed to the threads in blocks of this many (one hand-off per block: the paths
// from above of block k + 1 wait for block k's last row).
constexpr int kRowBlock = 8;

const sgm::Kernels& kernels_for(SgmSimd simd) {
  switch (simd) {
    case SgmSimd::kSse2: return *sgm::sse2_kernels();
    case SgmSimd::kAvx2: return *sgm::avx2_kernels();
    case SgmSimd::kNeon: return *sgm::neon_kernels();
    default: return sgm::scalar_kernels();
  }
}

std::string mib(std::size_t bytes) { return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB"; }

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

const char* to_string(SgmSimd simd) {
  switch (simd) {
    case SgmSimd::kAuto: return "auto";
    case SgmSimd::kScalar: return "scalar";
    case SgmSimd::kSse2: return "sse2";
    case SgmSimd::kAvx2: return "avx2";
    case SgmSimd::kNeon: return "neon";
  }
  return "unknown";
}

bool sgm_simd_available(SgmSimd simd) {
  switch (simd) {
    case SgmSimd::kAuto:
    case SgmSimd::kScalar: return true;
    case SgmSimd::kSse2: return sgm::sse2_kernels() != nullptr;
    case SgmSimd::kAvx2:
#if defined(__x86_64__) && defined(__GNUC__)
      return sgm::avx2_kernels() != nullptr && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt");
#else
      return false;
#endif
    case SgmSimd::kNeon: return sgm::neon_kernels() != nullptr;
  }
  return false;
}

std::size_t SgmMatcher::memory_bytes(const SgmConfig& c, int width, int height) {
  const std::size_t w = static_cast<std::size_t>(std::max(width, 0)), h = static_cast<std::size_t>(std::max(height, 0));
  const std::size_t nd = static_cast<std::size_t>(std::max(c.num_disparities, 0));
  const std::size_t ds = (nd + 15) / 16 * 16 + 16;
  const std::size_t threads = static_cast<std::size_t>(c.threads > 0 ? c.threads : 1);
  std::size_t bytes = w * h * nd * 2;                      // volume
  bytes += 2 * 3 * w * ds + 2 * 3 * w * 2;                 // vertical path rows (bytes) and their minima
  bytes += 2 * w * h * 4 + 2 * (w + 2 * kPad) * h;         // census images, padded views
  bytes += w * h * 2;                                      // result before the median
  bytes += threads * (kRowBlock * w * nd * 3 + nd * 2 + 4 * ds + 2 * w * 2);  // per thread: costs, sums, paths, LR
  return bytes;
}

SgmMatcher::~SgmMatcher() { stop_workers(); }

void SgmMatcher::stop_workers() {
  if (workers_.empty()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  changed_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
  quit_ = false;
  started_ = 0;
}

void SgmMatcher::init(const SgmConfig& c, int width, int height) {
  stop_workers();
  const int nd = c.num_disparities;
  if (nd < 2 || nd > 512) throw std::invalid_argument("sgm: num_disparities must be in [2, 512], got " + std::to_string(nd));
  if (width < 16 || height < 8 || width < nd) {
    throw std::invalid_argument("sgm: image " + std::to_string(width) + "x" + std::to_string(height) +
                                " too small: needs width >= 16 and >= num_disparities (" + std::to_string(nd) +
                                "), height >= 8");
  }
  if (width > 32767 || height > 32767) throw std::invalid_argument("sgm: image sides must be < 32768 pixels");
  if (c.paths != 4 && c.paths != 8) throw std::invalid_argument("sgm: paths must be 4 or 8, got " + std::to_string(c.paths));
  // A path value (at most the border cost 32 + P2) must fit a byte.
  if (c.p1 < 0 || c.p2 <= c.p1 || c.p2 > sgm::kMaxP2) {
    throw std::invalid_argument("sgm: penalties must satisfy 0 <= p1 < p2 <= " + std::to_string(sgm::kMaxP2) + ", got p1 " + std::to_string(c.p1) +
                                ", p2 " + std::to_string(c.p2));
  }
  if (c.p2_gradient_k < 0 || c.p2_gradient_k > 255) throw std::invalid_argument("sgm: p2_gradient_k must be in [0, 255]");
  if (c.uniqueness_ratio < 0 || c.uniqueness_ratio > 99) throw std::invalid_argument("sgm: uniqueness_ratio must be in [0, 99] percent");
  if (c.threads < 0 || c.threads > 64) throw std::invalid_argument("sgm: threads must be in [0, 64] (0 = the cores)");
  if (!sgm_simd_available(c.simd)) {
    throw std::invalid_argument(std::string("sgm: SIMD '") + to_string(c.simd) + "' is not available in this build or CPU");
  }
  config_ = c;
  threads_ = c.threads > 0 ? c.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  threads_ = std::min(threads_, height);
  config_.threads = threads_;
  const std::size_t need = memory_bytes(config_, width, height);
  if (need > c.max_bytes) {
    throw std::invalid_argument("sgm: " + std::to_string(width) + "x" + std::to_string(height) + " with " +
                                std::to_string(nd) + " disparities needs " + mib(need) + " of working memory (cost volume " +
                                mib(static_cast<std::size_t>(width) * height * nd * 2) + "), more than max_bytes " +
                                mib(c.max_bytes));
  }
  simd_ = c.simd;
  if (simd_ == SgmSimd::kAuto) {
    simd_ = sgm_simd_available(SgmSimd::kAvx2)   ? SgmSimd::kAvx2
            : sgm_simd_available(SgmSimd::kNeon) ? SgmSimd::kNeon
            : sgm_simd_available(SgmSimd::kSse2) ? SgmSimd::kSse2
                                                 : SgmSimd::kScalar;
  }
  width_ = width;
  height_ = height;
  nd_ = nd;
  dstride_ = (nd + 15) / 16 * 16 + 16;
  const std::size_t w = static_cast<std::size_t>(width), h = static_cast<std::size_t>(height);
  const std::size_t t = static_cast<std::size_t>(threads_), ds = static_cast<std::size_t>(dstride_);
  census_l_.assign(w * h, 0);
  census_r_.assign(w * h, 0);
  pad_.assign(2 * (w + 2 * kPad) * h, 0);
  volume_.assign(w * h * static_cast<std::size_t>(nd), 0);
  // Path slots: sentinels around the values, set once (the kernels never write them).
  auto init_slots = [&](std::vector<std::uint8_t>& v, std::size_t slots) {
    v.assign(slots * ds, 0);
    for (std::size_t s = 0; s < slots; ++s) {
      v[s * ds + kSlotOff - 1] = sgm::kSentinel;
      v[s * ds + kSlotOff + static_cast<std::size_t>(nd)] = sgm::kSentinel;
    }
  };
  init_slots(vbuf_, 2 * 3 * w);
  vmin_.assign(2 * 3 * w, 0);
  init_slots(zero_path_, 1);
  init_slots(hbuf_, 4 * t);
  zeros_.assign(static_cast<std::size_t>(nd), 0);
  cost_.assign(t * kRowBlock * w * static_cast<std::size_t>(nd), 0);
  sums_.assign(t * kRowBlock * w * static_cast<std::size_t>(nd), 0);
  pick_.assign(t * static_cast<std::size_t>(nd), 0);
  right_cost_.assign(t * w, 0);
  right_disp_.assign(t * w, 0);
  raw_.assign(w * h, 0);
  p2_lut_.assign(256, 0);
  for (int g = 0; g < 256; ++g) {
    const int p2 = c.p2_gradient_k > 0 ? c.p2 * c.p2_gradient_k / (c.p2_gradient_k + g) : c.p2;
    p2_lut_[static_cast<std::size_t>(g)] = static_cast<std::int16_t>(std::max(c.p1 + 1, p2));
  }
  job_ = Job::kNone;
  running_ = 0;
  barrier_count_ = 0;
  workers_.reserve(t - 1);
  for (int part = 1; part < threads_; ++part) workers_.emplace_back([this, part] { worker_loop(part); });
  // Wait until every worker runs, so whatever a new thread allocates as it starts happens at init.
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return started_ == threads_ - 1; });
}

void SgmMatcher::worker_loop(int part) {
  std::uint64_t seen = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++started_;
  }
  changed_.notify_all();
  for (;;) {
    Job job = Job::kNone;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return quit_ || job_serial_ != seen; });
      if (quit_) return;
      seen = job_serial_;
      job = job_;
    }
    do_job(job, part);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --running_;
    }
    changed_.notify_all();
  }
}

void SgmMatcher::run(Job job) {
  if (threads_ > 1) {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = job;
    running_ = threads_ - 1;
    ++job_serial_;
  }
  changed_.notify_all();
  do_job(job, 0);
  if (threads_ > 1) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return running_ == 0; });
  }
}

void SgmMatcher::barrier() {
  if (threads_ == 1) return;
  std::unique_lock<std::mutex> lock(mutex_);
  const std::uint64_t gen = barrier_gen_;
  if (++barrier_count_ == threads_) {
    barrier_count_ = 0;
    ++barrier_gen_;
    lock.unlock();
    changed_.notify_all();
    return;
  }
  changed_.wait(lock, [&] { return barrier_gen_ != gen; });
}

void SgmMatcher::do_job(Job job, int part) {
  switch (job) {
    case Job::kCensus: census_rows(part); break;
    case Job::kUp: up_pass(part); break;
    case Job::kRows: row_pass(part); break;
    case Job::kMedian: median_rows(part); break;
    case Job::kNone: break;
  }
}

void SgmMatcher::compute(const std::uint8_t* left, std::size_t left_stride, const std::uint8_t* right,
                         std::size_t right_stride, std::int16_t* out, std::size_t out_stride) {
  left_ = left;
  right_ = right;
  left_stride_ = left_stride;
  right_stride_ = right_stride;
  out_ = out;
  out_stride_ = out_stride;
  run(Job::kCensus);
  run(Job::kUp);
  rows_down_ = 0;  // no worker runs between jobs
  run(Job::kRows);
  if (config_.median) run(Job::kMedian);
}

void SgmMatcher::census_rows(int part) {
  const int w = width_, h = height_, pw = w + 2 * kPad;
  for (int eye = 0; eye < 2; ++eye) {
    const std::uint8_t* src = eye == 0 ? left_ : right_;
    const std::size_t stride = eye == 0 ? left_stride_ : right_stride_;
    for (int y = part; y < h; y += threads_) {
      const std::uint8_t* s = src + static_cast<std::size_t>(y) * stride;
      std::uint8_t* p = pad_.data() + (static_cast<std::size_t>(eye) * h + y) * pw;
      std::fill(p, p + kPad, s[0]);
      std::copy(s, s + w, p + kPad);
      std::fill(p + kPad + w, p + pw, s[w - 1]);
    }
  }
  barrier();  // every padded row is written before any census reads its neighbours
  for (int eye = 0; eye < 2; ++eye) {
    std::uint32_t* dst = eye == 0 ? census_l_.data() : census_r_.data();
    for (int y = part; y < h; y += threads_) {
      const std::uint8_t* rows[7];
      for (int k = 0; k < 7; ++k) {
        const int yy = std::clamp(y + k - 3, 0, h - 1);
        rows[k] = pad_.data() + (static_cast<std::size_t>(eye) * h + yy) * pw + kPad;
      }
      sgm::census_row(rows, w, config_.census, dst + static_cast<std::size_t>(y) * w);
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
  const sgm::Kernels& k = kernels_for(simd_);
  std::uint8_t* cost = cost_.data() + static_cast<std::size_t>(part) * kRowBlock * w * nd;
  const std::uint8_t* zero = zero_path_.data() + kSlotOff;
  auto slot = [&](int parity, int dir, int x) {
    return vbuf_.data() + ((static_cast<std::size_t>(parity) * 3 + dir) * w + x) * ds + kSlotOff;
  };
  auto vmin = [&](int parity, int dir, int x) -> std::int16_t& {
    return vmin_[(static_cast<std::size_t>(parity) * 3 + dir) * w + x];
  };
  for (int i = 0; i < h; ++i) {
    const int y = h - 1 - i, yp = y + 1;
    const int cur = i & 1, prev = cur ^ 1;
    if (x0 < x1) {
      k.cost_row(census_l_.data() + static_cast<std::size_t>(y) * w, census_r_.data() + static_cast<std::size_t>(y) * w,
                 x0, x1, nd, cost);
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
  const sgm::Kernels& k = kernels_for(simd_);
  const std::size_t block = static_cast<std::size_t>(kRowBlock) * w * nd;
  std::uint8_t* costs = cost_.data() + static_cast<std::size_t>(part) * block;
  std::int16_t* sums_block = sums_.data() + static_cast<std::size_t>(part) * block;
  std::uint8_t* hb = hbuf_.data() + static_cast<std::size_t>(part) * 4 * ds + kSlotOff;
  std::int16_t* rc = right_cost_.data() + static_cast<std::size_t>(part) * w;
  std::int16_t* rd = right_disp_.data() + static_cast<std::size_t>(part) * w;
  const std::uint8_t* zero = zero_path_.data() + kSlotOff;
  std::int16_t* dst_base = config_.median ? raw_.data() : out_;
  const std::size_t dst_stride = config_.median ? static_cast<std::size_t>(w) : out_stride_;
  auto slot = [&](int parity, int dir, int x) {
    return vbuf_.data() + ((static_cast<std::size_t>(parity) * 3 + dir) * w + x) * ds + kSlotOff;
  };
  auto vmin = [&](int parity, int dir, int x) -> std::int16_t& {
    return vmin_[(static_cast<std::size_t>(parity) * 3 + dir) * w + x];
  };
  const std::size_t row_elems = static_cast<std::size_t>(w) * nd;
  for (int y0 = part * kRowBlock; y0 < h; y0 += threads_ * kRowBlock) {
    const int y1 = std::min(y0 + kRowBlock, h);
    // Paths from above: the previous block's last row must be complete (two row slots: row y + 1
    // overwrites y - 1's only after the block holding y has published, i.e. finished reading them).
    if (threads_ > 1 && y0 > 0) {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return rows_down_ >= y0; });
    }
    for (int y = y0; y < y1; ++y) {
      std::uint8_t* cost = costs + static_cast<std::size_t>(y - y0) * row_elems;
      std::int16_t* sums = sums_block + static_cast<std::size_t>(y - y0) * row_elems;
      k.cost_row(census_l_.data() + static_cast<std::size_t>(y) * w, census_r_.data() + static_cast<std::size_t>(y) * w,
                 0, w, nd, cost);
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
    if (threads_ > 1) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        rows_down_ = y1;
      }
      changed_.notify_all();
    }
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
      std::int16_t* final_sums = pick_.data() + static_cast<std::size_t>(part) * nd;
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
