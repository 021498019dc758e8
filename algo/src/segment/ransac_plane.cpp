#include "stereonav/algo/segment/ransac_plane.h"

#include "stereonav/algo/segment/plane_math.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace stereonav::segment {
namespace {

struct Candidate {
  cloud::Plane plane;
  std::uint32_t preview_inliers = 0;
};

// Orients n toward `up` and checks the tilt; false when the plane is too steep.
bool orient_and_check(cloud::Plane& p, const Eigen::Vector3f& up, float cos_max_tilt) {
  float c = p.n.dot(up);
  if (c < 0.0f) {
    p.n = -p.n;
    p.d = -p.d;
    c = -c;
  }
  return c >= cos_max_tilt;
}

// Branch-free count so the compiler vectorises it.
std::uint32_t count_within(const float* x, const float* y, const float* z, std::size_t n, const cloud::Plane& p,
                           float threshold) {
  const float a = p.n.x(), b = p.n.y(), c = p.n.z(), d = p.d;
  std::uint32_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    count += plane_math::inlier(a, b, c, d, threshold, x[i], y[i], z[i]) ? 1u : 0u;
  }
  return count;
}

}  // namespace

ConfigError validate(const RansacConfig& c) {
  if (!(c.distance_threshold_m > 0.0f) || !(c.distance_threshold_m < 10.0f)) return "distance_threshold_m";
  if (!(c.max_tilt_rad >= 0.0f) || !(c.max_tilt_rad < deg_to_rad(90.0f))) return "max_tilt_rad";
  if (!(std::fabs(c.up.norm() - 1.0f) < 1e-3f)) return "up";
  if (c.max_iterations == 0) return "max_iterations";
  if (!(c.confidence > 0.0f && c.confidence < 1.0f)) return "confidence";
  if (c.min_inliers < 3) return "min_inliers";
  if (c.preview_points < 16) return "preview_points";
  if (c.finalists == 0 || c.finalists > 16) return "finalists";
  if (c.refine_iterations == 0 || c.refine_iterations > 100) return "refine_iterations";
  if (!(c.min_inlier_fraction >= 0.0f && c.min_inlier_fraction < 1.0f)) return "min_inlier_fraction";
  if (!(c.max_floor_offset_m > 0.0f)) return "max_floor_offset_m";  // NaN fails too; infinity: unchecked
  return nullptr;
}

RansacPlane::RansacPlane(std::size_t max_points, const RansacConfig& c)
    : config_(c), cos_max_tilt_(std::cos(c.max_tilt_rad)), rng_(c.seed) {
  px_.reserve_at_init(c.preview_points);
  py_.reserve_at_init(c.preview_points);
  pz_.reserve_at_init(c.preview_points);
  mask_.reserve_at_init(max_points);
}

bool floor_height_plausible(const cloud::Plane& p, const RansacConfig& c) {
  if (std::isinf(c.max_floor_offset_m)) return true;
  const float up = p.n.dot(c.up);  // >= cos(max tilt) > 0 for an oriented candidate
  return std::fabs(p.d) <= c.max_floor_offset_m * up;  // |-d / up| <= offset
}

FloorRejection floor_count_rejection(std::uint32_t inliers, std::size_t points, const RansacConfig& c) {
  if (inliers < c.min_inliers) return FloorRejection::kMinInliers;
  if (static_cast<double>(inliers) < static_cast<double>(c.min_inlier_fraction) * static_cast<double>(points)) {
    return FloorRejection::kInlierFraction;
  }
  return FloorRejection::kNone;
}

bool RansacPlane::plausible_height(const cloud::Plane& p) const { return floor_height_plausible(p, config_); }

std::uint32_t RansacPlane::count_inliers(cloud::CloudView pts, const cloud::Plane& p) const {
  return count_within(pts.x, pts.y, pts.z, pts.size, p, config_.distance_threshold_m);
}

void RansacPlane::select_inliers(cloud::CloudView pts, const cloud::Plane& p) {
  const float a = p.n.x(), b = p.n.y(), c = p.n.z(), d = p.d, t = config_.distance_threshold_m;
  std::uint8_t* m = mask_.data();
  for (std::size_t i = 0; i < pts.size; ++i) {
    m[i] = plane_math::inlier(a, b, c, d, t, pts.x[i], pts.y[i], pts.z[i]) ? 1 : 0;
  }
}

// Least-squares plane through the inliers of `plane`: the smallest-eigenvalue direction of their
// covariance. Two branch-free passes (mean, then covariance about it) that vectorise: sums are
// kept in float within blocks of kBlock points and in double across blocks, and centring on the
// mean first keeps the covariance free of cancellation.
bool RansacPlane::refine(cloud::CloudView pts, cloud::Plane& plane) const {
  constexpr std::size_t kBlock = 1024;
  const float a = plane.n.x(), b = plane.n.y(), c = plane.n.z(), d = plane.d, t = config_.distance_threshold_m;
  double n = 0, sx = 0, sy = 0, sz = 0;
  for (std::size_t base = 0; base < pts.size; base += kBlock) {
    const std::size_t end = std::min(pts.size, base + kBlock);
    float bn = 0, bx = 0, by = 0, bz = 0;
    for (std::size_t i = base; i < end; ++i) {
      const float x = pts.x[i], y = pts.y[i], z = pts.z[i];
      const float w = plane_math::inlier(a, b, c, d, t, x, y, z) ? 1.0f : 0.0f;
      bn += w;
      bx += w * x;
      by += w * y;
      bz += w * z;
    }
    n += bn;
    sx += bx;
    sy += by;
    sz += bz;
  }
  if (n < 3) return false;
  const auto mx = static_cast<float>(sx / n), my = static_cast<float>(sy / n), mz = static_cast<float>(sz / n);
  double cxx = 0, cxy = 0, cxz = 0, cyy = 0, cyz = 0, czz = 0;
  for (std::size_t base = 0; base < pts.size; base += kBlock) {
    const std::size_t end = std::min(pts.size, base + kBlock);
    float bxx = 0, bxy = 0, bxz = 0, byy = 0, byz = 0, bzz = 0;
    for (std::size_t i = base; i < end; ++i) {
      const float x = pts.x[i], y = pts.y[i], z = pts.z[i];
      const float w = plane_math::inlier(a, b, c, d, t, x, y, z) ? 1.0f : 0.0f;
      const float qx = w * (x - mx), qy = w * (y - my), qz = w * (z - mz);  // w² = w
      bxx += qx * qx;
      bxy += qx * qy;
      bxz += qx * qz;
      byy += qy * qy;
      byz += qy * qz;
      bzz += qz * qz;
    }
    cxx += bxx;
    cxy += bxy;
    cxz += bxz;
    cyy += byy;
    cyz += byz;
    czz += bzz;
  }
  Eigen::Matrix3d cov;
  cov << cxx, cxy, cxz, cxy, cyy, cyz, cxz, cyz, czz;
  cov /= n;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success) return false;
  const Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();  // eigenvalues ascending
  cloud::Plane refined;
  refined.n = normal.cast<float>();
  refined.d = static_cast<float>(-normal.dot(Eigen::Vector3d(sx / n, sy / n, sz / n)));
  if (!orient_and_check(refined, config_.up, cos_max_tilt_)) return false;
  plane = refined;
  return true;
}

Status RansacPlane::fit(cloud::CloudView pts, FloorFit& out) {
  out = FloorFit{};
  if (pts.size > mask_.capacity()) return Status::kCapacityExceeded;
  mask_.resize(pts.size);
  std::fill(mask_.begin(), mask_.end(), std::uint8_t{0});
  if (pts.size < config_.min_inliers || pts.size < 3) {
    out.rejected = FloorRejection::kNoPlane;
    return Status::kNoFloor;
  }
  rng_.reseed(config_.seed);  // each frame is reproducible on its own
  const auto n = static_cast<std::uint32_t>(pts.size);

  // Preview subset: all points when the cloud is small, else a random sample.
  const std::uint32_t np = std::min<std::uint32_t>(n, config_.preview_points);
  px_.resize(np);
  py_.resize(np);
  pz_.resize(np);
  for (std::uint32_t i = 0; i < np; ++i) {
    const std::uint32_t j = (np == n) ? i : rng_.below(n);
    px_[i] = pts.x[j];
    py_[i] = pts.y[j];
    pz_[i] = pts.z[j];
  }

  Candidate best[16];
  std::uint32_t nbest = 0;
  const std::uint32_t k_finalists = config_.finalists;
  const double log_fail = std::log(1.0 - static_cast<double>(config_.confidence));
  std::uint64_t needed = config_.max_iterations;
  const std::uint64_t max_samples = std::uint64_t{config_.max_iterations} * 8;

  std::uint32_t off_height = 0;  // samples that gave a plane within the tilt limit but off the height band
  while (out.hypotheses < needed && out.samples < max_samples) {
    ++out.samples;
    // Every other sample is local (NAPSAC-style): the second and third points are drawn near the
    // first in cloud order. Voxels come out in scan order, so index neighbours are mostly spatial
    // neighbours, and a floor that is a small part of the view still yields all-floor triples.
    const std::uint32_t i0 = rng_.below(n);
    std::uint32_t i1, i2;
    if ((out.samples & 1u) == 0 && n > 2 * kLocalSpan) {
      i1 = local_index(i0, n);
      i2 = local_index(i0, n);
    } else {
      i1 = rng_.below(n);
      i2 = rng_.below(n);
    }
    const float p0[3] = {pts.x[i0], pts.y[i0], pts.z[i0]};
    const float p1[3] = {pts.x[i1], pts.y[i1], pts.z[i1]};
    const float p2[3] = {pts.x[i2], pts.y[i2], pts.z[i2]};
    cloud::Plane h;
    // Degenerate samples (repeated or collinear points) give no plane.
    if (!plane_math::from_points(p0, p1, p2, h.n.data(), h.d)) continue;
    if (!orient_and_check(h, config_.up, cos_max_tilt_)) continue;
    // A plane far from the expected floor height (a table top) is not scored: it would crowd the
    // floor out of the finalists. The refined plane is checked again below.
    if (!plausible_height(h)) {
      ++off_height;
      continue;
    }
    ++out.hypotheses;
    const std::uint32_t score =
        count_within(px_.data(), py_.data(), pz_.data(), np, h, config_.distance_threshold_m);
    // Keep the top finalists, best first (insertion into a tiny sorted array).
    if (nbest < k_finalists || score > best[nbest - 1].preview_inliers) {
      std::uint32_t pos = nbest < k_finalists ? nbest++ : nbest - 1;
      while (pos > 0 && best[pos - 1].preview_inliers < score) {
        best[pos] = best[pos - 1];
        --pos;
      }
      best[pos] = Candidate{h, score};
      // Adaptive count: draws needed for an all-inlier triple with the given confidence.
      const double w = static_cast<double>(best[0].preview_inliers) / np;
      const double p_good = w * w * w;
      if (p_good >= 1.0) {
        needed = 1;
      } else if (p_good > 0.0) {
        const double k = log_fail / std::log(1.0 - p_good);
        needed = std::min<std::uint64_t>(config_.max_iterations, static_cast<std::uint64_t>(std::ceil(k)));
      }
    }
  }
  if (nbest == 0) {
    out.rejected = off_height > 0 ? FloorRejection::kHeight : FloorRejection::kNoPlane;
    return Status::kNoFloor;
  }

  // Finalists scored on every point, best first. A finalist whose inliers, fitted by least squares,
  // form a plane steeper than the limit is a slope or wall seen in a slice: it is dropped, not kept
  // as a floor that fits nothing.
  std::uint32_t counts[16];
  for (std::uint32_t i = 0; i < nbest; ++i) counts[i] = count_inliers(pts, best[i].plane);
  std::uint32_t best_count = 0;
  cloud::Plane plane;
  bool have_plane = false, height_rejected = false;
  for (std::uint32_t round = 0; round < nbest && !have_plane; ++round) {
    std::uint32_t pick = 0;
    for (std::uint32_t i = 1; i < nbest; ++i) {
      if (counts[i] > counts[pick]) pick = i;
    }
    if (counts[pick] == 0) break;
    plane = best[pick].plane;
    best_count = counts[pick];
    counts[pick] = 0;
    have_plane = refine(pts, plane);
    if (have_plane && !plausible_height(plane)) {
      have_plane = false;  // the least-squares plane left the height band: not this one
      height_rejected = true;
    }
    if (have_plane) best_count = count_inliers(pts, plane);
  }
  if (!have_plane) {
    out.rejected = height_rejected ? FloorRejection::kHeight : FloorRejection::kNoPlane;
    return Status::kNoFloor;
  }
  // Further rounds re-select the inliers, kept only while they do not lose any.
  for (std::uint32_t it = 1; it < config_.refine_iterations; ++it) {
    cloud::Plane refined = plane;
    if (!refine(pts, refined) || !plausible_height(refined)) break;
    const std::uint32_t c = count_inliers(pts, refined);
    if (c < best_count) break;
    const bool converged = (refined.n - plane.n).norm() < 1e-6f && std::fabs(refined.d - plane.d) < 1e-6f;
    plane = refined;
    best_count = c;
    if (converged) break;
  }
  // Counts are checked last, on the refined plane; the count is reported even when too few.
  out.candidate_inliers = best_count;
  out.rejected = floor_count_rejection(best_count, n, config_);
  if (out.rejected != FloorRejection::kNone) return Status::kNoFloor;
  select_inliers(pts, plane);
  out.found = true;
  out.plane = plane;
  out.inliers = best_count;
  return Status::kOk;
}

}  // namespace stereonav::segment
