// Hand-written RANSAC for the floor plane (paper eq. 7–8), constrained to normals within
// max_tilt of the up axis so a wall is never taken for the floor, and to planes that are
// plausible against the extrinsics: the cloud is in the robot frame, where the camera's height and
// pitch put the floor at z = 0, so its height there must be within max_floor_offset_m, and it must
// hold min_inlier_fraction of the points (pure noise fits a plane with ~2 % of them).
//  - deterministic: a seeded PCG32 generator (same seed, same result on every platform);
//  - preview scoring: each hypothesis is first scored on a fixed random subset, the best few
//    are then scored on every point (the classic cost of RANSAC is scoring losers fully);
//  - adaptive hypothesis count from the inlier ratio found so far (confidence, max_iterations);
//  - least-squares refinement (PCA of the inliers, Eigen), repeated with the inliers re-selected.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "stereonav/algo/cloud/extrinsics.h"
#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/fixed/fixed_vector.h"
#include "stereonav/algo/fixed/status.h"

namespace stereonav::segment {

struct RansacConfig {
  float distance_threshold_m = 0.02f;       // eq. 8 distance for an inlier
  float max_tilt_rad = deg_to_rad(15.0f);   // normal within this angle of `up`
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();  // in the cloud's frame (robot: +z)
  std::uint32_t max_iterations = 500;       // hypotheses that pass the tilt test
  float confidence = 0.999f;                // of having drawn an all-inlier sample
  std::uint32_t min_inliers = 50;           // fewer: "no floor"
  // Fewer than this fraction of the points: "no floor". A real floor in view is 20–90 % of the
  // voxels (PCL's table scenes 24 % and 91 %), uniform noise fits 1–4 %.
  float min_inlier_fraction = 0.05f;
  // |height of the plane at the robot origin| (along `up`) above this: "no floor". With the cloud
  // in the robot frame the extrinsics put the floor at 0; a plane 0.15 m off is a table, a step or
  // extrinsics that are wrong. Infinity when the height is unknown (a cloud without extrinsics).
  float max_floor_offset_m = 0.15f;
  std::uint32_t preview_points = 512;       // subset each hypothesis is first scored on
  std::uint32_t finalists = 4;              // hypotheses scored on all points
  std::uint32_t refine_iterations = 3;      // least-squares + re-select rounds, >= 1
  std::uint64_t seed = 0x5EEDu;
};

// Why a fit found no floor (kNone when it found one).
enum class FloorRejection : std::uint8_t {
  kNone = 0,
  kNoPlane,          // too few points, or no sample gave a plane within the tilt limit
  kMinInliers,       // the best plane has fewer than min_inliers
  kInlierFraction,   // ... or fewer than min_inlier_fraction of the points
  kHeight,           // every candidate was off the expected floor height by more than max_floor_offset_m
};
constexpr const char* to_string(FloorRejection r) {
  switch (r) {
    case FloorRejection::kNone: return "none";
    case FloorRejection::kNoPlane: return "no_plane";
    case FloorRejection::kMinInliers: return "min_inliers";
    case FloorRejection::kInlierFraction: return "inlier_fraction";
    case FloorRejection::kHeight: return "height";
  }
  return "unknown";
}

ConfigError validate(const RansacConfig& c);

// The plausibility tests of a fit, shared by RansacPlane and the GPU pipeline's fit.
// The plane's height at the origin along c.up is within c.max_floor_offset_m (n oriented up).
bool floor_height_plausible(const cloud::Plane& p, const RansacConfig& c);
// `inliers` of `points` is at least c.min_inliers and c.min_inlier_fraction; else why not.
FloorRejection floor_count_rejection(std::uint32_t inliers, std::size_t points, const RansacConfig& c);

struct FloorFit {
  bool found = false;
  FloorRejection rejected = FloorRejection::kNone;  // why not, when !found
  cloud::Plane plane;                    // n·p + d = 0, unit n with n·up > 0
  std::uint32_t inliers = 0;      // of the points given; 0 when !found
  std::uint32_t candidate_inliers = 0;  // the best plane's inliers, also when it was rejected for too few
  std::uint32_t hypotheses = 0;   // samples that passed the degeneracy and tilt tests
  std::uint32_t samples = 0;      // samples drawn
};

// PCG32 (O'Neill, pcg-random.org): small state, fast, identical output everywhere.
class Pcg32 {
 public:
  explicit Pcg32(std::uint64_t seed) { reseed(seed); }
  void reseed(std::uint64_t seed) {
    state_ = 0;
    next();
    state_ += seed;
    next();
  }
  std::uint32_t next() {
    const std::uint64_t old = state_;
    state_ = old * 6364136223846793005ull + kInc;
    const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<std::uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }
  // Uniform in [0, n) (Lemire's multiply-shift; the tiny bias is irrelevant for sampling).
  std::uint32_t below(std::uint32_t n) {
    return static_cast<std::uint32_t>((static_cast<std::uint64_t>(next()) * n) >> 32);
  }

 private:
  static constexpr std::uint64_t kInc = 1442695040888963407ull;
  std::uint64_t state_ = 0;
};

class RansacPlane {
 public:
  // Sized for clouds of up to `max_points`. Init-time only.
  RansacPlane(std::size_t max_points, const RansacConfig& c);

  const RansacConfig& config() const { return config_; }

  // Fits the floor. kNoFloor when no plane within the tilt and height limits has min_inliers and
  // min_inlier_fraction (FloorFit::rejected says which);
  // kCapacityExceeded when the cloud is larger than max_points (nothing is fitted).
  Status fit(cloud::CloudView pts, FloorFit& out);

  // 1 for each inlier of the last successful fit (indices of the cloud given to fit()).
  const std::uint8_t* inlier_mask() const { return mask_.data(); }

 private:
  static constexpr std::uint32_t kLocalSpan = 48;  // points either side of a local sample's first

  std::uint32_t count_inliers(cloud::CloudView pts, const cloud::Plane& p) const;
  bool refine(cloud::CloudView pts, cloud::Plane& plane) const;
  // The plane's height at the origin along `up` is within max_floor_offset_m (n oriented up).
  bool plausible_height(const cloud::Plane& p) const;
  void select_inliers(cloud::CloudView pts, const cloud::Plane& p);
  std::uint32_t local_index(std::uint32_t i0, std::uint32_t n) {
    const std::uint32_t lo = i0 > kLocalSpan ? i0 - kLocalSpan : 0;
    const std::uint32_t hi = (i0 + kLocalSpan < n) ? i0 + kLocalSpan : n - 1;
    return lo + rng_.below(hi - lo + 1);
  }

  RansacConfig config_;
  float cos_max_tilt_;
  Pcg32 rng_;
  FixedVector<float> px_, py_, pz_;  // the preview subset
  FixedVector<std::uint8_t> mask_;
};

}  // namespace stereonav::segment
