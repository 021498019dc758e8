#include "stereonav/algo/filter/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace stereonav {
namespace {

constexpr float kMaxFinite = std::numeric_limits<float>::max();

std::uint32_t log2_ceil(std::uint64_t n) {
  std::uint32_t bits = 0;
  while ((std::uint64_t{1} << bits) < n) ++bits;
  return bits;
}

}  // namespace

const char* validate(const VoxelGridConfig& c) {
  if (!(c.leaf_m >= 1.0e-4f) || !(c.leaf_m <= 100.0f)) return "leaf_m";
  if (c.max_voxels == 0 || c.max_voxels > (1u << 26)) return "max_voxels";
  return nullptr;
}

VoxelGrid::VoxelGrid(const VoxelGridConfig& c)
    : config_(c), inv_leaf_(1.0f / c.leaf_m) {
  // Load factor <= 0.5 keeps linear probes short and guarantees an empty slot exists.
  const std::uint32_t bits = log2_ceil(std::uint64_t{c.max_voxels} * 2);
  shift_ = 64 - bits;
  slots_.reserve_at_init(std::size_t{1} << bits);
  slots_.resize(slots_.capacity());
  for (Slot& s : slots_) s = Slot{kEmpty, kNone, 0};
  sum_x_.reserve_at_init(c.max_voxels);
  sum_y_.reserve_at_init(c.max_voxels);
  sum_z_.reserve_at_init(c.max_voxels);
  count_.reserve_at_init(c.max_voxels);
  slot_of_.reserve_at_init(c.max_voxels);
}

void VoxelGrid::begin_frame() {
  for (std::uint32_t s : slot_of_) slots_[s].key = kEmpty;
  sum_x_.clear();
  sum_y_.clear();
  sum_z_.clear();
  count_.clear();
  slot_of_.clear();
  stats_ = VoxelStats{};
}

std::uint32_t VoxelGrid::find_or_insert(std::uint64_t key) {
  const std::size_t mask = slots_.size() - 1;
  std::size_t s = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
  for (;;) {
    Slot& slot = slots_[s];
    if (slot.key == key) return slot.voxel;
    if (slot.key == kEmpty) break;
    s = (s + 1) & mask;
  }
  if (count_.full()) return kNone;
  const auto v = static_cast<std::uint32_t>(count_.size());
  slots_[s] = Slot{key, v, 0};
  sum_x_.push_back(0.0f);
  sum_y_.push_back(0.0f);
  sum_z_.push_back(0.0f);
  count_.push_back(0);
  slot_of_.push_back(static_cast<std::uint32_t>(s));
  return v;
}

Status VoxelGrid::finish(PointCloud& out, VoxelStats& stats) const {
  const std::size_t n = count_.size();
  stats = stats_;
  stats.voxels = static_cast<std::uint32_t>(n);
  if (out.resize(n) != Status::kOk) {
    out.clear();
    return Status::kCapacityExceeded;
  }
  float* ox = out.x();
  float* oy = out.y();
  float* oz = out.z();
  for (std::size_t v = 0; v < n; ++v) {
    // Division, not a reciprocal multiply: the same rounding as PCL's centroid.
    const float n_v = static_cast<float>(count_[v]);
    ox[v] = sum_x_[v] / n_v;
    oy[v] = sum_y_[v] / n_v;
    oz[v] = sum_z_[v] / n_v;
  }
  return stats.degraded() ? Status::kCapacityExceeded : Status::kOk;
}

namespace {

// 1.0f when a == b, else 0.0f, by integer arithmetic only: GCC compiles (a == b) ? 1 : 0 on
// the hot path into a branch, which mispredicts on alternating voxels.
inline float unit_if_equal(std::uint64_t a, std::uint64_t b) {
  const std::uint64_t diff = a ^ b;
  const auto differ = static_cast<std::uint32_t>((diff | (0 - diff)) >> 63);  // 1 unless equal
  const std::uint32_t bits = (differ - 1u) & 0x3f800000u;                      // 1.0f or +0.0f
  float w;
  std::memcpy(&w, &bits, sizeof w);
  return w;
}

// By value, so the caller's accumulator never has its address taken and stays in a register
// (a spilled accumulator turns the per-point add into a store-to-load chain).
VoxelGrid::Run run_of(std::uint64_t key, Eigen::Array4f sums) {
  alignas(16) float v[4];
  Eigen::Map<Eigen::Array4f, Eigen::Aligned16> out(v);
  out = sums;
  return VoxelGrid::Run{key, v[0], v[1], v[2], static_cast<std::uint32_t>(v[3])};
}

}  // namespace

void VoxelGrid::close_runs(RunPair& runs) {
  add_run(run_of(runs.key_b, runs.b));
  add_run(run_of(runs.key_a, runs.a));
  runs = RunPair{};
}

void VoxelGrid::add_block(Block& blk, RunPair& runs) {
  // Keys in their own loop: it widens to 64 bits and vectorises on its own.
  for (std::size_t i = 0; i < blk.n; ++i) blk.key[i] = pack(blk.ix[i], blk.iy[i], blk.iz[i]);
  // Both runs live in registers inside the loop. A point adds to A or B by weight, not by
  // branch (GCC turns a select into a branch, which mispredicts on exactly the alternating
  // pattern this is for); only a third key branches.
  // Evicted runs are parked and added after the loop: no call inside it, so the accumulators
  // stay in (caller-saved) vector registers instead of round-tripping through the stack.
  std::uint64_t ka = runs.key_a, kb = runs.key_b;
  Eigen::Array4f a = runs.a, b = runs.b;
  std::size_t parked = 0;
  for (std::size_t i = 0; i < blk.n; ++i) {
    if (blk.use[i] == 0) continue;
    const std::uint64_t k = blk.key[i];
    if (k != ka && k != kb) {
      blk.parked_key[parked] = kb;
      Eigen::Map<Eigen::Array4f, Eigen::Aligned16>(blk.parked_sum[parked]) = b;
      ++parked;
      kb = ka;
      b = a;
      ka = k;
      a.setZero();
    }
    const Eigen::Array4f p = Eigen::Map<const Eigen::Array4f, Eigen::Aligned16>(blk.p[i]);
    const Eigen::Array4f pa = p * unit_if_equal(k, ka);
    a += pa;
    b += p - pa;
  }
  for (std::size_t j = 0; j < parked; ++j) {
    const float* v = blk.parked_sum[j];
    add_run(Run{blk.parked_key[j], v[0], v[1], v[2], static_cast<std::uint32_t>(v[3])});
  }
  runs.key_a = ka;
  runs.key_b = kb;
  runs.a = a;
  runs.b = b;
  // Counts ride in a float lane, exact below 2^24: flush long runs well before that.
  if (runs.a[3] > 8.0e6f || runs.b[3] > 8.0e6f) close_runs(runs);
}

Status VoxelGrid::downsample(CloudView in, PointCloud& out, VoxelStats& stats) {
  // The same block path as the fused pass, so both give bit-identical sums.
  Block blk;
  begin_frame();
  RunPair runs;
  constexpr float kLim = static_cast<float>(kKeyBias);
  for (std::size_t base = 0; base < in.size; base += Block::kSize) {
    const std::size_t n = std::min(Block::kSize, in.size - base);
    const float* px = in.x + base;
    const float* py = in.y + base;
    const float* pz = in.z + base;
    std::uint32_t oor = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const float x = px[i], y = py[i], z = pz[i];
      const float fx = x * inv_leaf_, fy = y * inv_leaf_, fz = z * inv_leaf_;
      // NaN and ±Inf fail these comparisons too: non-finite points are skipped, not counted.
      const bool finite = (std::fabs(x) <= kMaxFinite) & (std::fabs(y) <= kMaxFinite) & (std::fabs(z) <= kMaxFinite);
      const bool in_key = (fx > -kLim) & (fx < kLim) & (fy > -kLim) & (fy < kLim) & (fz > -kLim) & (fz < kLim);
      blk.ix[i] = floor_to_int(in_key ? fx : 0.0f);
      blk.iy[i] = floor_to_int(in_key ? fy : 0.0f);
      blk.iz[i] = floor_to_int(in_key ? fz : 0.0f);
      blk.p[i][0] = x;
      blk.p[i][1] = y;
      blk.p[i][2] = z;
      blk.p[i][3] = 1.0f;
      blk.use[i] = static_cast<std::int32_t>(finite & in_key);
      oor += static_cast<std::uint32_t>(finite & !in_key);
    }
    blk.n = n;
    stats_.out_of_range_points += oor;
    add_block(blk, runs);
  }
  close_runs(runs);
  return finish(out, stats);
}

}  // namespace stereonav
