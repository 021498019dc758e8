// The semi-global matcher: SIMD choice, working-memory sizing, init and the frame's sequence of
// passes (see sgm_matcher.h). The passes are in sgm_paths.cpp, the per-pixel selection, left-right
// check and median in sgm_select.cpp, the thread pool that runs them in sgm_workers.cpp, and the
// inner loops in sgm_kernels_*.cpp.
//
// Per frame:
//   1. census (rows split over the threads): both views padded by 4 replicated pixels, then the
//      census of every pixel;
//   2. upward pass (columns split): paths arriving from below (and the two lower diagonals with
//      8 paths), their sum stored in the volume (width x height x disparities; bytes with 4 paths,
//      int16 with 8); none with 5 paths (every path arrives from above or the side);
//   3. row pass (blocks of rows interleaved over the threads, top to bottom): the paths from
//      above (byte route: each chunk of columns waits only for the row above's chunk, 8 paths: a
//      block waits for the previous block's; a pipeline, the rest of a block overlaps the next's),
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
#include <stdexcept>
#include <string>
#include <thread>

#include "sgm_kernels.h"
#include "sgm_layout.h"

namespace stereonav::stereo {
namespace {

std::string mib(std::size_t bytes) { return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB"; }

}  // namespace

const char* to_string(SgmSimd simd) {
  switch (simd) {
    case SgmSimd::kAuto: return "auto";
    case SgmSimd::kScalar: return "scalar";
    case SgmSimd::kSse2: return "sse2";
    case SgmSimd::kAvx2: return "avx2";
    case SgmSimd::kAvx512: return "avx512";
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
    case SgmSimd::kAvx512:
#if defined(__x86_64__) && defined(__GNUC__)
      return sgm::avx512_kernels() != nullptr && __builtin_cpu_supports("avx512f") &&
             __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("popcnt") && __builtin_cpu_supports("bmi2");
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
  const std::size_t block = sgm::kRowBlock * w * nd, pad = 2 * sgm::kPadBytes;
  std::size_t bytes = 2 * 3 * w * 2;                       // vertical paths' minima
  bytes += 2 * w * h * 4 + 2 * (w + 2 * sgm::kPad) * h;    // census images, padded views
  bytes += (c.census == SgmCensus::k5x5 ? 3 : 4) * h * (w + (nd + 63) / 64 * 64);  // the right census in byte planes
  bytes += w * h * 2;                                      // result before the median
  bytes += threads * (block + sgm::kRowBlock * (nd * 2 + 2 * ds + 2 * w * 2) + 4 * 128);  // per thread: costs, sums, paths, LR
  if (c.paths == 4 || c.paths == 5) {
    const std::size_t dirs = c.paths == 5 ? 3 : 1;
    if (c.paths == 4) bytes += w * h * nd + pad;                             // byte volume
    bytes += std::max<std::size_t>(threads, 2) * dirs * (block + sgm::kRowBlock * w * 2) + pad;  // paths from above, minima
    bytes += threads * sgm::kRowBlock * (w * nd + pad);  // left-to-right paths
  } else {
    bytes += w * h * nd * 2;                   // int16 volume
    bytes += 2 * 3 * w * ds;                   // vertical path rows
    bytes += threads * block * 2;              // per thread: a block's sums
  }
  return bytes;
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
  if (c.paths != 4 && c.paths != 5 && c.paths != 8) {
    throw std::invalid_argument("sgm: paths must be 4, 5 or 8, got " + std::to_string(c.paths));
  }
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
                                mib(static_cast<std::size_t>(width) * height * nd * (c.paths == 5 ? 0 : c.paths == 4 ? 1 : 2)) +
                                "), more than max_bytes " +
                                mib(c.max_bytes));
  }
  simd_ = c.simd;
  if (simd_ == SgmSimd::kAuto) {
    simd_ = sgm_simd_available(SgmSimd::kAvx512) ? SgmSimd::kAvx512
            : sgm_simd_available(SgmSimd::kAvx2)   ? SgmSimd::kAvx2
            : sgm_simd_available(SgmSimd::kNeon) ? SgmSimd::kNeon
            : sgm_simd_available(SgmSimd::kSse2) ? SgmSimd::kSse2
                                                 : SgmSimd::kScalar;
  }
  width_ = width;
  height_ = height;
  planes_ = c.census == SgmCensus::k5x5 ? 3 : 4;
  nd_ = nd;
  dstride_ = (nd + 15) / 16 * 16 + 16;
  const std::size_t w = static_cast<std::size_t>(width), h = static_cast<std::size_t>(height);
  census_rrev_.assign(static_cast<std::size_t>(planes_) * h * plane_stride(), 0);  // the padding stays 0
  const std::size_t t = static_cast<std::size_t>(threads_), ds = static_cast<std::size_t>(dstride_);
  census_l_.assign(w * h, 0);
  census_r_.assign(w * h, 0);
  pad_.assign(2 * (w + 2 * sgm::kPad) * h, 0);
  const std::size_t block = static_cast<std::size_t>(sgm::kRowBlock) * w * static_cast<std::size_t>(nd);
  const std::size_t pad = 2 * static_cast<std::size_t>(sgm::kPadBytes);
  // One route's buffers only; the other's are released.
  const bool bytes = c.paths != 8;
  down_dirs_ = c.paths == 5 ? 3 : 1;
  std::vector<std::int16_t>().swap(volume_);
  std::vector<std::int16_t>().swap(sums_);
  std::vector<std::uint8_t>().swap(volume8_);
  std::vector<std::uint8_t>().swap(down_);
  std::vector<std::uint8_t>().swap(lr_);
  std::vector<std::int16_t>().swap(down_min_);
  if (bytes) {
    if (c.paths == 4) volume8_.assign(w * h * static_cast<std::size_t>(nd) + pad, 0);
    const std::size_t dirs = static_cast<std::size_t>(down_dirs_);
    const std::size_t rows = t * dirs * down_slots();  // one thread: two blocks (down_row)
    down_.assign(rows * w * static_cast<std::size_t>(nd) + pad, 0);
    down_min_.assign(rows * w, 0);
    lr_.assign(t * sgm::kRowBlock * (w * static_cast<std::size_t>(nd) + pad), 0);
  } else {
    volume_.assign(w * h * static_cast<std::size_t>(nd), 0);
    sums_.assign(t * block, 0);
  }
  // Path slots: sentinels around the values, set once (the kernels never write them).
  auto init_slots = [&](std::vector<std::uint8_t>& v, std::size_t slots) {
    v.assign(slots * ds, 0);
    for (std::size_t s = 0; s < slots; ++s) {
      v[s * ds + sgm::kSlotOff - 1] = sgm::kSentinel;
      v[s * ds + sgm::kSlotOff + static_cast<std::size_t>(nd)] = sgm::kSentinel;
    }
  };
  init_slots(vbuf_, bytes ? 0 : 2 * 3 * w);
  vmin_.assign(2 * 3 * w, 0);
  init_slots(zero_path_, 1);
  // Per thread: two ping-pong pairs (8 paths) or a pair per block row (4 paths), apart from the next thread's.
  hbuf_.assign(t * per_thread(kHbSlots * ds), 0);
  for (std::size_t part = 0; part < t; ++part) {
    for (std::size_t slot = 0; slot < kHbSlots; ++slot) {
      std::uint8_t* v = hb_slot(static_cast<int>(part), static_cast<int>(slot));
      v[-1] = sgm::kSentinel;
      v[nd] = sgm::kSentinel;
    }
  }
  zeros_.assign(std::max(w, static_cast<std::size_t>(nd)), 0);  // a path sum's start; a row of minima 0
  cost_.assign(t * block, 0);
  pick_.assign(t * per_thread(sgm::kRowBlock * static_cast<std::size_t>(nd) * 2) / 2, 0);
  right_cost_.assign(t * per_thread(sgm::kRowBlock * w * 2) / 2, 0);
  right_disp_.assign(t * per_thread(sgm::kRowBlock * w * 2) / 2, 0);
  raw_.assign(w * h, 0);
  p2_lut_.assign(256, 0);
  for (int g = 0; g < 256; ++g) {
    p2_lut_[static_cast<std::size_t>(g)] = static_cast<std::int16_t>(sgm_pixel::adapted_p2(c.p1, c.p2, c.p2_gradient_k, g));
  }
  down_progress_.reset(new Progress[t]);
  job_ = Job::kNone;
  running_ = 0;
  barrier_count_ = 0;
  workers_.reserve(t - 1);
  for (int part = 1; part < threads_; ++part) workers_.emplace_back([this, part] { worker_loop(part); });
  // Wait until every worker runs, so whatever a new thread allocates as it starts happens at init.
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return started_ == threads_ - 1; });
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
  if (config_.paths != 5) run(Job::kUp);  // 5 paths: every path arrives from above or the side
  rows_down_ = 0;  // no worker runs between jobs
  for (int part = 0; part < threads_; ++part) down_progress_[static_cast<std::size_t>(part)].v = -1;
  run(Job::kRows);
  if (config_.median) run(Job::kMedian);
}

}  // namespace stereonav::stereo
