#include "stereonav/algo/filter/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

// add_block uses Eigen's packet layer (SSE on x86-64, NEON on Jetson) directly: the run
// accumulators must stay in vector registers. PacketBlock<__m128> trips this GCC warning.
#pragma GCC diagnostic ignored "-Wignored-attributes"

namespace stereonav::filter {
namespace {

constexpr float kMaxFinite = std::numeric_limits<float>::max();

std::uint32_t log2_ceil(std::uint64_t n) {
  std::uint32_t bits = 0;
  while ((std::uint64_t{1} << bits) < n) ++bits;
  return bits;
}

}  // namespace

ConfigError validate(const VoxelGridConfig& c) {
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
  for (Slot& s : slots_) s = Slot{{0.0f, 0.0f, 0.0f, 0.0f}, kEmpty, 0};
  used_.reserve_at_init(c.max_voxels);
}

void VoxelGrid::begin_frame() {
  for (std::uint32_t s : used_) slots_[s].key = kEmpty;
  used_.clear();
  stats_ = VoxelStats{};
}

VoxelGrid::Slot* VoxelGrid::find_or_insert(std::uint64_t key) {
  const std::size_t mask = slots_.size() - 1;
  std::size_t s = home_slot(key);
  for (;;) {
    Slot& slot = slots_[s];
    if (slot.key == key) return &slot;
    if (slot.key == kEmpty) break;
    s = (s + 1) & mask;
  }
  if (used_.full()) return nullptr;
  used_.push_back(static_cast<std::uint32_t>(s));
  slots_[s] = Slot{{0.0f, 0.0f, 0.0f, 0.0f}, key, 0};
  return &slots_[s];
}

Status VoxelGrid::finish(cloud::PointCloud& out, VoxelStats& stats) const {
  const std::size_t n = used_.size();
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
    const Slot& s = slots_[used_[v]];
    // Division, not a reciprocal multiply: the same rounding as PCL's centroid.
    const float n_v = s.sum[3];
    ox[v] = s.sum[0] / n_v;
    oy[v] = s.sum[1] / n_v;
    oz[v] = s.sum[2] / n_v;
  }
  return stats.degraded() ? Status::kCapacityExceeded : Status::kOk;
}

void VoxelGrid::close_runs(RunPair& runs) {
  add_sums(runs.key_b, runs.b);
  add_sums(runs.key_a, runs.a);
  runs = RunPair{};
}

void VoxelGrid::add_block(Block& blk, RunPair& runs) {
  using Eigen::internal::Packet4f;
  using Eigen::internal::padd;
  using Eigen::internal::pset1;
  using Eigen::internal::pand;
  using Eigen::internal::pandnot;
  using Eigen::internal::por;
  using Eigen::internal::pset1frombits;
  const std::size_t n = blk.n;  // a local: the parked stores below could alias blk.n
  // Pad to a multiple of 4 with unused points: the loop below takes points four at a time.
  for (std::size_t i = n; i < ((n + 3) & ~std::size_t{3}); ++i) {
    blk.use[i] = 0;
    blk.x[i] = blk.y[i] = blk.z[i] = 0.0f;
    blk.ix[i] = blk.iy[i] = blk.iz[i] = 0;
  }
  // Keys in their own loop: it widens to 64 bits and vectorises on its own.
  for (std::size_t i = 0; i < n; ++i) blk.key[i] = pack(blk.ix[i], blk.iy[i], blk.iz[i]);

  // Both runs live in vector registers as (x, y, z, count). A point adds to A or B by bit mask,
  // not by branch, and a third voxel evicts B (parked, added to the table after the loop) without
  // a branch either: the park is always written and only kept (parked += evict) when it happened.
  // Runs flip between two voxels on a noisy floor and evict unpredictably as a row crosses
  // voxels; branches there mispredict on nearly every point (measured: 2x slower).
  static_assert(Eigen::internal::unpacket_traits<Packet4f>::size == 4, "needs 4-float SIMD packets");
  std::uint64_t ka = runs.key_a, kb = runs.key_b;
  Packet4f a = Eigen::internal::pload<Packet4f>(runs.a);
  Packet4f b = Eigen::internal::pload<Packet4f>(runs.b);
  const Packet4f one = pset1<Packet4f>(1.0f);
  std::size_t parked = 0;
  for (std::size_t i0 = 0; i0 < n; i0 += 4) {
    // Four points from SoA to (x, y, z, 1) each, in registers (a scalar build of the vector
    // would stall on store forwarding).
    Eigen::internal::PacketBlock<Packet4f, 4> pts;
    pts.packet[0] = Eigen::internal::pload<Packet4f>(blk.x + i0);
    pts.packet[1] = Eigen::internal::pload<Packet4f>(blk.y + i0);
    pts.packet[2] = Eigen::internal::pload<Packet4f>(blk.z + i0);
    pts.packet[3] = one;
    Eigen::internal::ptranspose(pts);
    for (std::size_t j = 0; j < 4; ++j) {
      const std::size_t i = i0 + j;
      if (blk.use[i] == 0) continue;
      const std::uint64_t k = blk.key[i];
      const std::uint32_t differ_a = k != ka;
      const std::uint32_t evict = differ_a & static_cast<std::uint32_t>(k != kb);
      Eigen::internal::pstore(blk.parked_sum[parked], b);
      blk.parked_key[parked] = kb;
      parked += evict;
      // Arithmetic selects: GCC compiles `evict ? ka : kb` here into a branch, not a cmov.
      const std::uint64_t keep_mask = std::uint64_t{evict} - 1;  // all ones unless evicting
      kb = (kb & keep_mask) | (ka & ~keep_mask);
      ka = (ka & keep_mask) | (k & ~keep_mask);
      // Bit-mask selects (latency 1) rather than multiplies keep the run chains short.
      const Packet4f em = pset1frombits<Packet4f>(0u - evict);  // all ones when evicting
      b = por(pandnot(b, em), pand(a, em));
      a = pandnot(a, em);
      // The point joins A after an eviction or when it matches A; else it matches B.
      const std::uint32_t to_a = 1u - (differ_a & (1u - evict));
      const Packet4f am = pset1frombits<Packet4f>(0u - to_a);
      a = padd(a, pand(pts.packet[j], am));
      b = padd(b, pandnot(pts.packet[j], am));
    }
  }
  for (std::size_t j = 0; j < parked; ++j) add_sums(blk.parked_key[j], blk.parked_sum[j]);
  runs.key_a = ka;
  runs.key_b = kb;
  Eigen::internal::pstore(runs.a, a);
  Eigen::internal::pstore(runs.b, b);
}

Status VoxelGrid::downsample(cloud::CloudView in, cloud::PointCloud& out, VoxelStats& stats) {
  if (in.size > kMaxFramePoints) {
    stats = VoxelStats{};
    out.clear();
    return Status::kInvalidArgument;
  }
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
      blk.x[i] = x;
      blk.y[i] = y;
      blk.z[i] = z;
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

}  // namespace stereonav::filter
