// Ray-cast renderer of the synthetic stereo room cloud: geometry, stereo noise, and hole model.
#include "stereonav/sim/synthetic_room.h"

#include <cmath>
#include <cstdint>
#include <limits>

// Clang honours the standard pragma; keeping a*b+c unfused keeps the bits the same on FMA targets.
// (GCC ignores it; build stereonav_sim with -ffp-contract=off there for cross-target bit identity.)
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif

namespace stereonav::sim {

RoomScene default_room() {
  RoomScene s;
  auto add = [&s](float x0, float y0, float z0, float x1, float y1, float z1) {
    s.boxes[s.box_count].min_m = Eigen::Vector3f(x0, y0, z0);
    s.boxes[s.box_count].max_m = Eigen::Vector3f(x1, y1, z1);
    ++s.box_count;
  };
  add(2.0f, 0.3f, 0.0f, 2.5f, 0.8f, 0.5f);    // 0.5 m cube, 2 m ahead, left of centre
  add(3.0f, -1.0f, 0.0f, 3.5f, -0.5f, 0.5f);  // 0.5 m cube, 3 m ahead, right of centre
  add(3.8f, -0.2f, 0.0f, 4.3f, 0.3f, 0.25f);  // low step: hard for height thresholds
  add(4.5f, 1.2f, 0.0f, 4.8f, 1.5f, 2.6f);    // pillar, floor to ceiling
  add(5.5f, -3.5f, 0.0f, 6.2f, -2.9f, 0.9f);  // cabinet against the right wall
  return s;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// ---- Random numbers: integer-only, so every platform and standard library gives the same stream.

constexpr std::uint64_t kGamma = 0x9E3779B97F4A7C15ull;
constexpr std::uint64_t kNoiseSalt = 0x6E6F697365ull;  // "noise"
constexpr std::uint64_t kHoleSalt = 0x686F6C6573ull;   // "holes"

constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// splitmix64: a sequential stream for the hole model.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    state_ += kGamma;
    return mix64(state_);
  }
  // Uniform in [0, n) for n < 2^32 (multiply-shift; the bias is far below anything we measure).
  std::uint32_t below(std::uint32_t n) {
    return static_cast<std::uint32_t>(((next() >> 32) * static_cast<std::uint64_t>(n)) >> 32);
  }
  // True with probability percent/100.
  bool chance(std::uint32_t percent) { return below(100) < percent; }

 private:
  std::uint64_t state_;
};

// ln(x) for x in (0, 1] from + - * / only: frexp is exact, then ln(m) = 2 atanh(s) with
// s = (m-1)/(m+1), |s| <= 0.172, whose odd series converges to double precision in 12 terms.
double log_unit_interval(double x) {
  static constexpr double kInvOdd[12] = {1.0,      1.0 / 3,  1.0 / 5,  1.0 / 7,
                                         1.0 / 9,  1.0 / 11, 1.0 / 13, 1.0 / 15,
                                         1.0 / 17, 1.0 / 19, 1.0 / 21, 1.0 / 23};
  int e = 0;
  double m = std::frexp(x, &e);  // x = m * 2^e, m in [0.5, 1)
  if (m < 0.70710678118654752) {
    m *= 2.0;
    --e;
  }
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;
  double sum = 0.0;
  for (int k = 11; k >= 0; --k) sum = sum * s2 + kInvOdd[k];  // Horner in s^2
  return 2.0 * s * sum + static_cast<double>(e) * 0.69314718055994531;
}

// cos(2*pi*v) for v in [0, 1) from + - * / only: reduce to the nearest quarter turn (exact), then
// Taylor series on [-pi/4, pi/4], which converge to double precision in 9 terms.
double cos_turns(double v) {
  const double q4 = v * 4.0;
  const double qf = std::floor(q4 + 0.5);
  const int quadrant = static_cast<int>(qf) & 3;
  const double x = (q4 - qf) * 1.5707963267948966;
  const double x2 = x * x;
  double c = 1.0, cterm = 1.0, s = x, sterm = x;
  for (int k = 1; k <= 9; ++k) {
    cterm *= -x2 / static_cast<double>((2 * k - 1) * (2 * k));
    sterm *= -x2 / static_cast<double>((2 * k) * (2 * k + 1));
    c += cterm;
    s += sterm;
  }
  switch (quadrant) {  // cos(x + q*pi/2)
    case 0:
      return c;
    case 1:
      return -s;
    case 2:
      return -c;
    default:
      return s;
  }
}

// A standard normal sample for pixel `index`: counter-based (Box-Muller on two hashed words), so a
// pixel's noise depends only on the seed and its index, not on what other pixels did.
double pixel_gaussian(std::uint64_t key, std::uint64_t index) {
  const std::uint64_t a = mix64(key + (2 * index + 1) * kGamma);
  const std::uint64_t b = mix64(key + (2 * index + 2) * kGamma);
  constexpr double kTwoPow53Inv = 1.0 / 9007199254740992.0;
  const double u1 = static_cast<double>((a >> 11) + 1) * kTwoPow53Inv;  // (0, 1]
  const double u2 = static_cast<double>(b >> 11) * kTwoPow53Inv;        // [0, 1)
  return std::sqrt(-2.0 * log_unit_interval(u1)) * cos_turns(u2);
}

// ---- Geometry, in doubles and plain structs so no library code sits in the arithmetic.

struct Vec3 {
  double x, y, z;
};

struct Hit {
  double t;  // ray parameter; with the optical ray (a, b, 1) it is exactly the optical depth
  std::uint8_t label;
};

struct AabbD {
  double lo[3], hi[3];
};

class RoomCaster {
 public:
  RoomCaster(const RoomScene& scene, const cloud::RigidTransform& opt_to_robot) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R_[r][c] = static_cast<double>(opt_to_robot.R(r, c));
    o_ = {opt_to_robot.t.x(), opt_to_robot.t.y(), opt_to_robot.t.z()};
    floor_ = scene.floor_z_m;
    ceiling_ = scene.ceiling_z_m;
    front_ = scene.front_wall_x_m;
    back_ = scene.back_wall_x_m;
    left_ = scene.left_wall_y_m;
    right_ = scene.right_wall_y_m;
    box_count_ = scene.box_count < RoomScene::kMaxBoxes ? scene.box_count : RoomScene::kMaxBoxes;
    for (std::size_t i = 0; i < box_count_; ++i) {
      for (int k = 0; k < 3; ++k) {
        boxes_[i].lo[k] = scene.boxes[i].min_m[k];
        boxes_[i].hi[k] = scene.boxes[i].max_m[k];
      }
    }
  }

  // Robot-frame direction of the optical ray (a, b, 1).
  Vec3 direction(double a, double b) const {
    return {R_[0][0] * a + R_[0][1] * b + R_[0][2], R_[1][0] * a + R_[1][1] * b + R_[1][2],
            R_[2][0] * a + R_[2][1] * b + R_[2][2]};
  }

  double origin_z() const { return o_.z; }

  Hit cast(const Vec3& d) const {
    Hit h{kInf, label::kNone};
    auto consider = [&h](double t, std::uint8_t l) {
      if (t > 0.0 && t < h.t) {
        h.t = t;
        h.label = l;
      }
    };
    // The room: only the plane each direction component points at can be hit first.
    if (d.z < 0.0) consider((floor_ - o_.z) / d.z, label::kFloor);
    if (d.z > 0.0) consider((ceiling_ - o_.z) / d.z, label::kCeiling);
    if (d.x > 0.0) consider((front_ - o_.x) / d.x, label::kFrontWall);
    if (d.x < 0.0) consider((back_ - o_.x) / d.x, label::kBackWall);
    if (d.y > 0.0) consider((left_ - o_.y) / d.y, label::kLeftWall);
    if (d.y < 0.0) consider((right_ - o_.y) / d.y, label::kRightWall);
    // Boxes: slab test, clipped to the nearest hit so far.
    const double o[3] = {o_.x, o_.y, o_.z};
    const double dir[3] = {d.x, d.y, d.z};
    for (std::size_t i = 0; i < box_count_; ++i) {
      double t_near = -kInf, t_far = h.t;
      bool miss = false;
      for (int k = 0; k < 3 && !miss; ++k) {
        if (dir[k] == 0.0) {
          miss = o[k] < boxes_[i].lo[k] || o[k] > boxes_[i].hi[k];
          continue;
        }
        double t1 = (boxes_[i].lo[k] - o[k]) / dir[k];
        double t2 = (boxes_[i].hi[k] - o[k]) / dir[k];
        if (t1 > t2) {
          const double tmp = t1;
          t1 = t2;
          t2 = tmp;
        }
        if (t1 > t_near) t_near = t1;
        if (t2 < t_far) t_far = t2;
        miss = t_near > t_far;
      }
      // t_near <= 0: the camera is inside the box, which the scene contract excludes; ignore it.
      if (!miss && t_near > 0.0 && t_near < h.t) {
        h.t = t_near;
        h.label = static_cast<std::uint8_t>(label::kBoxBase + i);
      }
    }
    return h;
  }

 private:
  double R_[3][3];
  Vec3 o_;
  double floor_, ceiling_, front_, back_, left_, right_;
  AabbD boxes_[RoomScene::kMaxBoxes];
  std::size_t box_count_;
};

// Per-pixel ray setup and truth classification shared by the render pass and the hole pass.
class PixelRays {
 public:
  PixelRays(const SyntheticCloudConfig& cfg, const RoomCaster& caster)
      : cam_(cfg.camera),
        caster_(caster),
        floor_z_(cfg.scene.floor_z_m),
        obstacle_top_(cfg.obstacle_top_m) {}

  double a(std::uint32_t u) const { return (static_cast<double>(u) - cam_.cx) / cam_.fx; }
  double b(std::uint32_t v) const { return (static_cast<double>(v) - cam_.cy) / cam_.fy; }
  Hit cast(std::uint32_t u, std::uint32_t v) const {
    return caster_.cast(caster_.direction(a(u), b(v)));
  }

  // Whether a hit counts as an obstacle point in the truth: box or wall, below obstacle_top_m.
  bool is_obstacle(const Hit& h, std::uint32_t u, std::uint32_t v) const {
    if (!label::is_wall(h.label) && !label::is_box(h.label)) return false;
    const double z = caster_.origin_z() + h.t * caster_.direction(a(u), b(v)).z;
    return z - floor_z_ < obstacle_top_;
  }

 private:
  const PinholeCamera& cam_;
  const RoomCaster& caster_;
  double floor_z_;
  double obstacle_top_;
};

void count_point(SyntheticCloudTruth& t, std::uint8_t l, bool obstacle, std::int64_t delta) {
  auto bump = [delta](std::size_t& c) {
    c = static_cast<std::size_t>(static_cast<std::int64_t>(c) + delta);
  };
  bump(t.valid_points);
  if (l == label::kFloor) bump(t.floor_points);
  if (l == label::kCeiling) bump(t.ceiling_points);
  if (label::is_wall(l)) bump(t.wall_points);
  if (label::is_box(l)) bump(t.box_points);
  if (obstacle) bump(t.obstacle_points);
}

// Blanks pixels of `out` in the shapes stereo matching fails in, until exactly `target` pixels that
// had depth are blank. Blobs (featureless patches) and scanline streaks (matching along epipolar
// lines) are placed preferentially on textureless surfaces; a little i.i.d. speckle tops it up.
class HolePuncher {
 public:
  HolePuncher(const SyntheticCloudConfig& cfg, const PixelRays& rays, cloud::PointCloud& out,
              SyntheticCloudTruth& truth)
      : w_(cfg.camera.width),
        h_(cfg.camera.height),
        rays_(rays),
        out_(out),
        truth_(truth),
        rng_(mix64(cfg.seed ^ kHoleSalt)) {
    // Shapes scale with the image so tiny test images get tiny holes.
    const double scale = static_cast<double>(w_) / 1280.0;
    blob_rx_max_ = clamp_radius(24.0 * scale);
    streak_len_min_ = clamp_radius(8.0 * scale);
    streak_len_max_ = clamp_radius(80.0 * scale);
  }

  void run(std::size_t target) {
    const std::size_t blob_goal = target * 65 / 100;
    const std::size_t streak_goal = blob_goal + target * 25 / 100;
    for (std::size_t tries = 0; done_ < blob_goal && tries < max_tries(blob_goal); ++tries)
      blob(blob_goal);
    for (std::size_t tries = 0; done_ < streak_goal && tries < max_tries(streak_goal); ++tries)
      streak(streak_goal);
    for (std::size_t tries = 0; done_ < target && tries < max_tries(target); ++tries) {
      const std::uint32_t u = rng_.below(w_);  // separate statements: argument order is unspecified
      const std::uint32_t v = rng_.below(h_);
      punch(u, v, target);
    }
    // Only reachable when very few pixels have depth: finish with a sweep so the count is exact.
    const std::size_t n = static_cast<std::size_t>(w_) * h_;
    const std::size_t start = rng_.below(static_cast<std::uint32_t>(n));
    for (std::size_t k = 0; k < n && done_ < target; ++k) {
      const std::size_t i = (start + k) % n;
      punch(static_cast<std::uint32_t>(i % w_), static_cast<std::uint32_t>(i / w_), target);
    }
  }

 private:
  static std::uint32_t clamp_radius(double r) {
    return r < 2.0 ? 2u : static_cast<std::uint32_t>(r);
  }
  std::size_t max_tries(std::size_t goal) const { return 1024 + 64 * (goal - done_); }

  // Textureless surfaces fail to match more often; boxes are assumed to be textured.
  bool accept_at(std::uint32_t u, std::uint32_t v) {
    const std::uint8_t l = rays_.cast(u, v).label;
    std::uint32_t percent = 30;
    if (l == label::kCeiling) percent = 100;
    if (label::is_wall(l)) percent = 80;
    if (l == label::kFloor) percent = 45;
    return rng_.chance(percent);
  }

  void blob(std::size_t goal) {
    const std::uint32_t cu = rng_.below(w_), cv = rng_.below(h_);
    if (!accept_at(cu, cv)) return;
    // Wider than tall or round: matching fails over patches that extend along the scanline.
    const std::int64_t rx = 2 + static_cast<std::int64_t>(rng_.below(blob_rx_max_ - 1));
    const std::int64_t ry_pct = 40 + static_cast<std::int64_t>(rng_.below(61));
    const std::int64_t ry = rx * ry_pct / 100 < 1 ? 1 : rx * ry_pct / 100;
    for (std::int64_t dy = -ry; dy <= ry && done_ < goal; ++dy) {
      const double f = 1.0 - static_cast<double>(dy * dy) / static_cast<double>(ry * ry);
      // A ragged outline: each row's half-width jitters by a pixel.
      const std::int64_t half = static_cast<std::int64_t>(static_cast<double>(rx) * std::sqrt(f)) +
                                static_cast<std::int64_t>(rng_.below(3)) - 1;
      for (std::int64_t dx = -half; dx <= half && done_ < goal; ++dx)
        punch_signed(std::int64_t{cu} + dx, std::int64_t{cv} + dy, goal);
    }
  }

  void streak(std::size_t goal) {
    const std::uint32_t su = rng_.below(w_), sv = rng_.below(h_);
    if (!accept_at(su, sv)) return;
    const std::int64_t len = static_cast<std::int64_t>(
        streak_len_min_ + rng_.below(streak_len_max_ - streak_len_min_ + 1));
    const std::int64_t rows = 1 + static_cast<std::int64_t>(rng_.below(2));
    for (std::int64_t dy = 0; dy < rows && done_ < goal; ++dy)
      for (std::int64_t dx = 0; dx < len && done_ < goal; ++dx)
        punch_signed(std::int64_t{su} + dx, std::int64_t{sv} + dy, goal);
  }

  void punch_signed(std::int64_t u, std::int64_t v, std::size_t goal) {
    if (u < 0 || v < 0 || u >= static_cast<std::int64_t>(w_) || v >= static_cast<std::int64_t>(h_))
      return;
    punch(static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(v), goal);
  }

  void punch(std::uint32_t u, std::uint32_t v, std::size_t goal) {
    if (done_ >= goal) return;
    const std::size_t i = static_cast<std::size_t>(v) * w_ + u;
    if (std::isnan(out_.z()[i])) return;  // already no depth
    out_.x()[i] = out_.y()[i] = out_.z()[i] = kNaN;
    const Hit hit = rays_.cast(u, v);
    count_point(truth_, hit.label, rays_.is_obstacle(hit, u, v), -1);
    ++truth_.hole_points;
    ++done_;
  }

  std::uint32_t w_, h_;
  const PixelRays& rays_;
  cloud::PointCloud& out_;
  SyntheticCloudTruth& truth_;
  SplitMix64 rng_;
  std::uint32_t blob_rx_max_, streak_len_min_, streak_len_max_;
  std::size_t done_ = 0;
};

bool config_valid(const SyntheticCloudConfig& cfg) {
  const PinholeCamera& c = cfg.camera;
  if (c.width == 0 || c.height == 0) return false;
  if (!(c.fx > 0.f) || !(c.fy > 0.f) || !std::isfinite(c.cx) || !std::isfinite(c.cy)) return false;
  if (!(cfg.disparity_noise_px >= 0.f)) return false;  // also rejects NaN
  if (cfg.disparity_noise_px > 0.f && !(c.baseline_m > 0.f)) return false;
  if (!(cfg.max_depth_m > 0.f)) return false;
  if (!(cfg.hole_fraction >= 0.f && cfg.hole_fraction <= 1.f)) return false;
  // The hole model draws coordinates with 32-bit arithmetic.
  return static_cast<std::uint64_t>(c.width) * c.height < (std::uint64_t{1} << 32);
}

}  // namespace

SyntheticCloudTruth render_room_cloud(const SyntheticCloudConfig& cfg, cloud::PointCloud& out,
                                      std::uint8_t* labels, std::size_t labels_capacity) {
  SyntheticCloudTruth truth;
  const cloud::RigidTransform opt_to_robot = cloud::optical_to_robot(cfg.extrinsics);
  cloud::Plane floor_robot;
  floor_robot.n = Eigen::Vector3f::UnitZ();
  floor_robot.d = -cfg.scene.floor_z_m;
  truth.floor_optical = cloud::transform_plane(floor_robot, opt_to_robot.inverse());

  const std::size_t n = static_cast<std::size_t>(cfg.camera.width) * cfg.camera.height;
  if (!config_valid(cfg) || out.capacity() < n || (labels != nullptr && labels_capacity < n)) {
    out.resize(0);
    return truth;
  }
  out.resize(n, cfg.camera.width, cfg.camera.height);

  const RoomCaster caster(cfg.scene, opt_to_robot);
  const PixelRays rays(cfg, caster);
  const double sigma = cfg.disparity_noise_px;
  const double fb = static_cast<double>(cfg.camera.fx) * cfg.camera.baseline_m;  // disparity*depth
  const double max_depth = cfg.max_depth_m;
  const std::uint64_t noise_key = mix64(cfg.seed ^ kNoiseSalt);
  float* xs = out.x();
  float* ys = out.y();
  float* zs = out.z();

  for (std::uint32_t v = 0; v < cfg.camera.height; ++v) {
    const double b = rays.b(v);
    for (std::uint32_t u = 0; u < cfg.camera.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * cfg.camera.width + u;
      const double a = rays.a(u);
      const Hit hit = caster.cast(caster.direction(a, b));
      if (labels != nullptr) labels[i] = hit.label;
      double z = hit.t;  // optical depth of the true surface point
      bool valid = hit.label != label::kNone;
      if (valid && sigma > 0.0) {
        // Stereo measures disparity fb/z; its error maps to depth error z^2/fb * sigma, along the
        // ray.
        const double disparity = fb / z + sigma * pixel_gaussian(noise_key, i);
        valid = disparity > 0.0;
        z = valid ? fb / disparity : z;
      }
      valid = valid && z <= max_depth;
      if (!valid) {
        xs[i] = ys[i] = zs[i] = kNaN;
        ++truth.out_of_range_points;
        continue;
      }
      xs[i] = static_cast<float>(a * z);
      ys[i] = static_cast<float>(b * z);
      zs[i] = static_cast<float>(z);
      count_point(truth, hit.label, rays.is_obstacle(hit, u, v), +1);
    }
  }

  const double wanted =
      std::floor(static_cast<double>(cfg.hole_fraction) * static_cast<double>(n) + 0.5);
  std::size_t target = static_cast<std::size_t>(wanted);
  if (target > truth.valid_points) target = truth.valid_points;
  HolePuncher(cfg, rays, out, truth).run(target);

  truth.ok = true;
  return truth;
}

}  // namespace stereonav::sim
