// stereonav's semi-global matcher (Hirschmüller 2008, with census costs as in libSGM), allocation-
// free after init: census transform (5x5, 24 bits; or libSGM's centre-symmetric 9x7), Hamming cost, path aggregation
// over 4 (or 8) directions with penalties P1 / P2 (P2 lowered where the left image has an intensity
// step along the path), winner-takes-all with a uniqueness ratio, parabolic sub-pixel fit, left-right
// check from the same aggregated costs (the right view's disparity is the minimum along the
// diagonal xr = x - d), and a 3x3 median. Speckles are removed by DisparityMatcher
// (SpeckleFilter, speckle_filter.h: cv::filterSpeckles' result), as for fixed-bm. docs/stereo.md has the details.
//
// Every buffer is sized in init() from width, height and disparity count; compute() never
// allocates. Work is shared by a fixed pool of threads started at init; each image column (vertical
// paths) and each row (horizontal paths, selection) is computed by exactly one thread in a fixed
// order, so the result does not depend on the thread count. The aggregation step has a scalar
// reference and SIMD versions (SSE2 / AVX2 on x86-64, NEON on aarch64) that give identical integers.
#pragma once

#include <atomic>
#include <memory>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace stereonav::stereo {

namespace sgm {
struct Kernels;
struct CensusRow;
}

enum class SgmSimd { kAuto, kScalar, kSse2, kAvx2, kNeon, kAvx512 };
// The census window: k5x5 = the 24 neighbours compared with the centre (Zabih & Woodfill 1994);
// kCs9x7 = the 31 centre-symmetric pairs of a 9x7 window (libSGM's default). 5x5 fattens
// foreground edges less (docs/stereo.md has both measured on the Middlebury pair).
enum class SgmCensus { k5x5, kCs9x7 };
const char* to_string(SgmSimd simd);
// Whether this build and CPU can run `simd` (kAuto and kScalar always can).
bool sgm_simd_available(SgmSimd simd);

struct SgmConfig {
  int num_disparities = 64;  // searched from 0, pixels; any value in [2, 512]
  // 4: left, right, up, down; 8: plus the four diagonals; 5: left, right, down and the two downward
  // diagonals (the paths arriving from above), in one top-to-bottom pass with no cost volume.
  int paths = 4;
  SgmCensus census = SgmCensus::k5x5;
  // Smoothness penalties in Hamming-cost units (a census cost is 0..24, or 0..31 for 9x7): P1 for a 1 px disparity
  // change between neighbours along a path, P2 for a larger one. libSGM's defaults.
  int p1 = 10, p2 = 120;  // p2 <= 223: a path value (<= 32 + P2) is a byte
  // P2 adapted to the left image's intensity step |dI| (grey levels) between a pixel and its path
  // predecessor: P2' = max(P1 + 1, P2 * k / (k + |dI|)); 0 = off (P2' = P2).
  int p2_gradient_k = 16;
  int uniqueness_ratio = 5;  // percent: a rival d (|d - best| > 1) with S*(100-u) < best*100 -> no match
  int disp12_max_diff = 1;   // left-right check, pixels; < 0 = off
  bool median = true;        // 3x3 median of the result
  int threads = 0;           // worker threads including the caller; 0 = std::thread::hardware_concurrency()
  SgmSimd simd = SgmSimd::kAuto;
  // The largest working memory init() accepts (bytes); larger images/disparity counts are refused.
  std::size_t max_bytes = std::size_t{1} << 30;
};

class SgmMatcher {
 public:
  SgmMatcher() = default;
  SgmMatcher(const SgmMatcher&) = delete;
  SgmMatcher& operator=(const SgmMatcher&) = delete;
  ~SgmMatcher();  // stops the workers

  static constexpr std::int16_t kNoMatch = -16;  // as OpenCV with min disparity 0, and fixed-bm

  // Working memory in bytes for this configuration and image size (what init() allocates, roughly).
  static std::size_t memory_bytes(const SgmConfig& config, int width, int height);
  // Init-time: validates (std::invalid_argument naming the rule and the numbers), allocates and
  // starts the workers.
  void init(const SgmConfig& config, int width, int height);
  // Rectified Mono8 views of the init size (strides in bytes) -> disparity in 1/16 pixel (left x
  // matches right x - d), kNoMatch where there is none; `out_stride` in elements. Never allocates.
  void compute(const std::uint8_t* left, std::size_t left_stride, const std::uint8_t* right, std::size_t right_stride,
               std::int16_t* out, std::size_t out_stride);

  const SgmConfig& config() const { return config_; }
  int threads() const { return threads_; }
  SgmSimd simd() const { return simd_; }  // the kernels in use (kAuto resolved)

 private:
  static constexpr std::size_t kPad8 = 64, kBlock8 = 2;  // = sgm::kPadBytes, sgm::kRowBlock (static_assert)
  enum class Job { kNone, kCensus, kUp, kRows, kMedian };
  void run(Job job);
  void do_job(Job job, int part);
  void census_rows(int part);
  void up_pass(int part);
  void row_pass(int part);
  void up_pass_bytes(int part);   // 4 and 5 paths: every path in bytes (sgm_paths_bytes.cpp)
  void row_pass_bytes(int part);
  void down_steps(int part, int y, const std::uint8_t* cost);  // row y's paths from above
  const sgm::Kernels& kernels() const;
  sgm::CensusRow census_at(int y) const;  // row y's census for the cost kernels
  // Byte route: the byte volume at (y, x) (4 paths); row y's path from above along direction dir
  // (0: down; 5 paths also 1: from the upper left, 2: from the upper right) at x, and its minima, in
  // the buffer of the thread that computes row y: a slot per row of its block (one thread: two
  // blocks' worth, alternating, as its next block reads its last one; with more, the next block is
  // another thread's, done with the row before this thread's next block starts).
  std::uint8_t* volume_bytes(int y, int x) {
    return volume8_.data() + kPad8 + (static_cast<std::size_t>(y) * width_ + x) * nd_;
  }
  std::size_t down_row(int y, int dir) const {
    const int block = y / static_cast<int>(kBlock8), part = block % threads_;
    const std::size_t slot = static_cast<std::size_t>(threads_ == 1 ? block & 1 : 0) * kBlock8 + static_cast<std::size_t>(y) % kBlock8;
    return (static_cast<std::size_t>(part) * down_dirs_ + dir) * down_slots() + slot;
  }
  std::size_t down_slots() const { return (threads_ == 1 ? 2 : 1) * kBlock8; }
  std::uint8_t* down_bytes(int y, int x, int dir = 0) {
    return down_.data() + kPad8 + (down_row(y, dir) * width_ + x) * nd_;
  }
  std::uint8_t* lr_row(int part, int r) {  // block row r of thread part: its left-to-right path
    return lr_.data() + kPad8 + (static_cast<std::size_t>(part) * kBlock8 + r) * (static_cast<std::size_t>(width_) * nd_ + 2 * kPad8);
  }
  // Per-thread scratch of the row pass, each thread's region kGap bytes apart from the next
  // (two threads writing one cache line would slow both).
  static constexpr std::size_t kGap = 128;
  std::size_t per_thread(std::size_t bytes) const { return (bytes + kGap + 63) / 64 * 64; }
  std::uint8_t* hb_slot(int part, int slot) {  // dstride_ bytes each, sentinels around the values
    return hbuf_.data() + part * per_thread(kHbSlots * static_cast<std::size_t>(dstride_)) +
           static_cast<std::size_t>(slot) * dstride_ + 8;
  }
  std::int16_t* right_cost(int part, int r) { return scratch16(right_cost_, width_, part, r); }
  std::int16_t* right_disp(int part, int r) { return scratch16(right_disp_, width_, part, r); }
  std::int16_t* pick_sums(int part, int r) { return scratch16(pick_, nd_, part, r); }
  std::int16_t* scratch16(std::vector<std::int16_t>& v, int n, int part, int r) {
    return v.data() + part * per_thread(kBlock8 * static_cast<std::size_t>(n) * 2) / 2 + static_cast<std::size_t>(r) * n;
  }
  static constexpr std::size_t kHbSlots = 2 * kBlock8 > 4 ? 2 * kBlock8 : 4;  // 4-path: a pair per block row; 8-path: 4
  std::int16_t* down_min(int y, int dir = 0) { return down_min_.data() + down_row(y, dir) * width_; }
  std::int16_t pick_pixel(const sgm::Kernels& k, int x, const std::int16_t* sums, std::int16_t* rc,
                          std::int16_t* rd) const;
  void check_left_right(const std::int16_t* rd, std::int16_t* dst) const;
  void median_rows(int part);
  void barrier();
  void wait_rows_down(int y0);
  void publish_rows_down(int y1);
  // Byte route: row y's paths from above are done for columns [0, x) (published by its thread).
  // wait_down returns once that holds; the steps of row y + 1 follow row y a chunk behind.
  void publish_down(int part, int y, int x);
  void wait_down(int y, int x);
  void worker_loop(int part);
  void stop_workers();

  SgmConfig config_;
  SgmSimd simd_ = SgmSimd::kScalar;
  int width_ = 0, height_ = 0, nd_ = 0, dstride_ = 0;  // dstride_: int16 per pixel in path buffers
  int threads_ = 1;
  int down_dirs_ = 1;  // byte route: paths from above kept per block row (1: down; 5 paths: 3)
  std::vector<std::uint32_t> census_l_, census_r_;  // width * height
  std::vector<std::uint8_t> census_rrev_;           // [planes][height][plane_stride()]: the right words' bytes, rows reversed
  std::size_t plane_stride() const { return static_cast<std::size_t>(width_) + (static_cast<std::size_t>(nd_) + 63) / 64 * 64; }
  int planes_ = 3;
  std::vector<std::uint8_t> pad_;                   // per thread: two padded source rows
  std::vector<std::int16_t> volume_;                // 8 paths: width * height * nd, sum of the upward paths
  // 4 paths: the path from below in bytes (width * height * nd); per thread a block of rows' paths
  // from above and left-to-right paths of a block of rows (kRowBlock * width * nd each) and the minima.
  std::vector<std::uint8_t> volume8_, down_, lr_;
  std::vector<std::int16_t> down_min_;
  std::vector<std::uint8_t> vbuf_;                  // vertical paths: [2 rows][3 dirs][width][dstride]
  std::vector<std::int16_t> vmin_;                  // [2 rows][3 dirs][width]: min over d of vbuf
  std::vector<std::uint8_t> zero_path_;             // dstride zeros with sentinels: a path's start
  std::vector<std::int16_t> zeros_;                 // max(width, nd) zeros: a path sum's start, a row of minima
  std::vector<std::uint8_t> cost_;                  // per thread: 8 rows * width * nd Hamming costs
  std::vector<std::int16_t> sums_;                  // per thread: 8 rows * width * nd, the paths' sums
  std::vector<std::int16_t> pick_;                  // per thread: nd, one pixel's complete sums
  std::vector<std::uint8_t> hbuf_;                  // per thread: 4 * dstride (two ping-pong pairs)
  // Per thread, per right column of the current row (reversed: index width - 1 - x_right): the
  // lowest sum any left pixel offered it along its diagonal, and at which disparity.
  std::vector<std::int16_t> right_cost_, right_disp_;
  std::vector<std::int16_t> raw_;                   // width * height: result before the median
  std::vector<std::int16_t> p2_lut_;                // 256: P2' by |dI|

  // The frame being computed (valid during compute()).
  const std::uint8_t* left_ = nullptr;
  const std::uint8_t* right_ = nullptr;
  std::size_t left_stride_ = 0, right_stride_ = 0;
  std::int16_t* out_ = nullptr;
  std::size_t out_stride_ = 0;

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable changed_;
  Job job_ = Job::kNone;
  // Written under mutex_, read by the polls before a wait (a frame's next job, or the end of its
  // current one, is usually microseconds away: no sleep, no wake-up then).
  std::atomic<std::uint64_t> job_serial_{0};
  std::atomic<int> running_{0};  // workers still on the current job
  int started_ = 0;
  bool quit_ = false;
  // Barrier (8 paths: the diagonals read neighbour columns of the previous row).
  int barrier_count_ = 0;
  std::uint64_t barrier_gen_ = 0;
  // Row pass: rows whose downward paths are complete (row y waits for y - 1). Waiters spin briefly
  // before they sleep: the next block is usually ready within microseconds, and waking a sleeping
  // thread costs more than that (sgm_workers.cpp).
  std::atomic<int> rows_down_{0};
  // Per thread (a cache line each): y * (width + 1) + x of its latest publish_down; -1 at a frame's
  // start. Sleepers: threads asleep in wait_down (publishers notify only when there are any).
  struct alignas(64) Progress {
    std::atomic<long long> v{-1};
  };
  std::unique_ptr<Progress[]> down_progress_;
  std::atomic<int> down_sleepers_{0};
};

}  // namespace stereonav::stereo
