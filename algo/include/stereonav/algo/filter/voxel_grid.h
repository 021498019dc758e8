// Voxel grid downsampling (paper eq. 3–5) over a hand-written open-addressing hash.
// Voxel index = floor(p / leaf), aligned to the frame's origin as PCL's VoxelGrid does, so the
// voxel counts match on the same points; each voxel outputs the centroid of its points.
// All memory is sized at construction; a frame with more voxels than capacity is marked degraded
// and the refused points are counted: never an overwrite, never a pass-through of raw points.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/filter/voxel_key.h"
#include "stereonav/algo/fixed/fixed_vector.h"
#include "stereonav/algo/fixed/status.h"

namespace stereonav::filter {

struct VoxelGridConfig {
  float leaf_m = 0.05f;               // cube edge
  std::uint32_t max_voxels = 131072;  // occupied voxels per frame (a 1280×720 room at 5 cm: ~43k)
};

ConfigError validate(const VoxelGridConfig& c);

struct VoxelStats {
  std::uint32_t voxels = 0;                 // occupied voxels output
  std::uint64_t overflow_points = 0;        // points refused because the table was full
  std::uint64_t out_of_range_points = 0;    // points whose index does not fit the 21-bit key
  bool degraded() const { return overflow_points != 0 || out_of_range_points != 0; }
};

class VoxelGrid {
 public:
  // The key math lives in voxel_key.h, shared with the GPU voxel hash (cuda/).
  static constexpr std::int32_t kKeyBits = voxel_key::kKeyBits;
  static constexpr std::int32_t kKeyBias = voxel_key::kKeyBias;
  static constexpr std::uint64_t kEmpty = voxel_key::kEmpty;
  // Counts are summed in float beside the coordinates (one vector add); they are exact below
  // 2^24, so a frame may hold at most that many points (larger frames are refused).
  static constexpr std::size_t kMaxFramePoints = std::size_t{1} << 24;

  explicit VoxelGrid(const VoxelGridConfig& c);

  const VoxelGridConfig& config() const { return config_; }

  // Starts a frame: forgets last frame's voxels (cost proportional to them, not to the table).
  void begin_frame();

  // Accumulates one point (metres, already filtered). False when refused (counted).
  bool add(float x, float y, float z) {
    std::int32_t ix, iy, iz;
    if (!index_of(x, y, z, ix, iy, iz)) {
      ++stats_.out_of_range_points;
      return false;
    }
    alignas(16) const float sums[4] = {x, y, z, 1.0f};
    return add_sums(pack(ix, iy, iz), sums);
  }

  // Adds the sums (x, y, z, count) of points in one voxel; a zero count is a no-op. False when
  // the table is full: the points are counted as overflow. `sums` is 16-byte aligned.
  bool add_sums(std::uint64_t key, const float* sums) {
    if (sums[3] == 0.0f) return true;
    Slot* slot = find_or_insert(key);
    if (slot == nullptr) {
      stats_.overflow_points += static_cast<std::uint64_t>(sums[3]);
      return false;
    }
    Eigen::Map<Eigen::Array4f, Eigen::Aligned16>(slot->sum) +=
        Eigen::Map<const Eigen::Array4f, Eigen::Aligned16>(sums);
    return true;
  }

  // A block of points prepared by a vectorised loop: robot-frame points (SoA) with their voxel
  // indices and a use flag (0: skip the point).
  struct Block {
    static constexpr std::size_t kSize = 256;  // points; the scratch stays in L1
    alignas(16) float x[kSize], y[kSize], z[kSize];  // metres
    alignas(16) std::int32_t ix[kSize], iy[kSize], iz[kSize];
    alignas(16) std::int32_t use[kSize];
    static_assert(kSize % 4 == 0, "add_block takes points four at a time");
    alignas(16) std::uint64_t key[kSize];
    alignas(16) float parked_sum[kSize + 1][4];  // runs evicted while adding this block (+1: the
    std::uint64_t parked_key[kSize + 1];         // branch-free park always writes one slot ahead)
    std::size_t n = 0;
  };

  // Two open runs, most recent first, each summing (x, y, z, count) in one 4-float vector.
  // Noisy floor points straddle a voxel boundary (the floor sits exactly on z = 0) and
  // alternate between two voxels; two runs absorb that without a table lookup or a
  // mispredicted branch per point.
  struct RunPair {
    std::uint64_t key_a = kEmpty, key_b = kEmpty;
    alignas(16) float a[4] = {0, 0, 0, 0};
    alignas(16) float b[4] = {0, 0, 0, 0};
  };

  // Adds the points of a prepared block, continuing (and leaving open) `runs`.
  void add_block(Block& block, RunPair& runs);
  // Flushes both runs into the table (end of frame).
  void close_runs(RunPair& runs);

  // floor(p * inv_leaf) per axis, exactly as std::floor for |v| < 2^31; false when out of key range.
  bool index_of(float x, float y, float z, std::int32_t& ix, std::int32_t& iy, std::int32_t& iz) const {
    return voxel_key::index_of(inv_leaf_, x, y, z, ix, iy, iz);
  }
  static std::int32_t floor_to_int(float v) { return voxel_key::floor_to_int(v); }
  static std::uint64_t pack(std::int32_t ix, std::int32_t iy, std::int32_t iz) {
    return voxel_key::pack(ix, iy, iz);
  }

  // Writes the centroids (out's capacity must be >= max_voxels) and the frame's stats.
  Status finish(cloud::PointCloud& out, VoxelStats& stats) const;

  // Convenience: begin_frame + add every finite point + finish.
  Status downsample(cloud::CloudView in, cloud::PointCloud& out, VoxelStats& stats);

  float inverse_leaf() const { return inv_leaf_; }
  std::uint32_t voxel_count() const { return static_cast<std::uint32_t>(used_.size()); }
  std::size_t table_slots() const { return slots_.size(); }

 private:
  // A voxel lives entirely in its slot (key and sums in one cache line), so adding a run costs
  // one memory access, not one per field.
  struct alignas(32) Slot {
    float sum[4];  // x, y, z in metres (summed in float, as PCL does), and the point count
    std::uint64_t key;
    std::uint64_t unused;
  };
  static_assert(sizeof(Slot) == 32, "two slots per cache line, never straddling one");

  Slot* find_or_insert(std::uint64_t key);
  // Fibonacci hashing: the top bits of key × 2^64/φ.
  std::size_t home_slot(std::uint64_t key) const {
    return static_cast<std::size_t>(voxel_key::home_slot(key, shift_));
  }

  VoxelGridConfig config_;
  float inv_leaf_;
  std::uint32_t shift_;  // 64 - log2(table slots)
  FixedVector<Slot> slots_;
  FixedVector<std::uint32_t> used_;  // slots in first-use order: the output order, and what to clear
  VoxelStats stats_;
};

}  // namespace stereonav::filter
