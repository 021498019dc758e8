// Ray casting of a box world into a rectified stereo pair: depth, disparity and textured images.
#include "stereonav/sim/stereo_renderer.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <thread>

namespace stereonav::sim {
namespace {

constexpr std::uint32_t kNoSurface = 0xFFFFFFFFu;
constexpr std::uint32_t kFloorSurface = 1;
constexpr std::uint32_t kCeilingSurface = 2;
constexpr std::uint32_t kBoxSurfaceBase = 16;  // box i, face f (axis * 2 + max side): 16 + 8 i + f
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Texture octaves: lattice cells from kCoarsestCell_m down, halving each octave. 10 octaves reach
// 0.6 mm cells, finer than a pixel of a 700 px camera at 0.4 m.
constexpr int kOctaves = 10;
constexpr float kCoarsestCell_m = 0.32f;
// An octave has full weight when its cell spans >= kFullCells_px pixels and none below
// kFadeStart_px: finer detail would alias differently in the two views.
constexpr float kFadeStart_px = 1.5f;
constexpr float kFullCells_px = 3.0f;
constexpr float kContrast = 2.2f;  // gain on the octave sum around mid-grey: BM wants strong texture

std::uint32_t hash3(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  std::uint32_t h = a * 0x8DA6B343u ^ b * 0xD8163841u ^ c * 0xCB1AB31Fu;
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

float lattice(std::int32_t ix, std::int32_t iy, std::uint32_t seed) {
  return static_cast<float>(hash3(static_cast<std::uint32_t>(ix), static_cast<std::uint32_t>(iy), seed) >> 8) *
         (1.f / 16777216.f);
}

// The four lattice values around a cell, kept while the pixels of a row stay in it.
struct Corners {
  std::int32_t is = 0, it = 0;
  std::uint32_t seed = 0;
  bool valid = false;
  float v00 = 0.f, v10 = 0.f, v01 = 0.f, v11 = 0.f;
};

// Value noise in [0, 1): smoothstep-interpolated lattice values, continuous across cells.
float value_noise(float s, float t, std::uint32_t seed, Corners& c) {
  const float fs = std::floor(s), ft = std::floor(t);
  const auto is = static_cast<std::int32_t>(fs), it = static_cast<std::int32_t>(ft);
  float a = s - fs, b = t - ft;
  a = a * a * (3.f - 2.f * a);
  b = b * b * (3.f - 2.f * b);
  if (!c.valid || c.is != is || c.it != it || c.seed != seed) {
    c = Corners{is, it, seed, true, lattice(is, it, seed), lattice(is + 1, it, seed), lattice(is, it + 1, seed),
                lattice(is + 1, it + 1, seed)};
  }
  const float top = c.v00 + (c.v10 - c.v00) * a, bottom = c.v01 + (c.v11 - c.v01) * a;
  return top + (bottom - top) * b;
}

// A standard normal deviate per (stream, frame, pixel): four 16-bit uniforms of two integer hashes
// summed (Irwin-Hall, variance 1/3) and rescaled to variance 1; bounded at +-3.46 sigma. No state,
// no libm: the same numbers on every target.
float gaussian(std::uint32_t stream, std::uint32_t frame, std::uint32_t pixel) {
  const std::uint32_t a = hash3(stream, frame, pixel);
  const std::uint32_t b = hash3(a, pixel + 0x68E31DA4u, frame ^ 0xB5297A4Du);
  const float sum = static_cast<float>((a & 0xFFFFu) + (a >> 16) + (b & 0xFFFFu) + (b >> 16));
  return (sum * (1.f / 65536.f) - 2.f) * 1.7320508f;
}

std::uint32_t surface_seed(const Scene& scene, std::uint32_t surface) {
  if (surface == kFloorSurface) return 0x0F100Fu;
  if (surface == kCeilingSurface) return 0xCE111Bu;
  const std::uint32_t box = (surface - kBoxSurfaceBase) / 8, face = (surface - kBoxSurfaceBase) % 8;
  return hash3(scene.boxes[box].texture_seed, box, face);
}

}  // namespace

Scene stereo_demo_room() {
  Scene s;
  s.floor_z_m = 0.f;
  s.has_ceiling = true;
  s.ceiling_z_m = 2.6f;
  auto add = [&s](float x0, float y0, float z0, float x1, float y1, float z1) {
    s.boxes[s.box_count].box.min_m = Eigen::Vector3f(x0, y0, z0);
    s.boxes[s.box_count].box.max_m = Eigen::Vector3f(x1, y1, z1);
    s.boxes[s.box_count].texture_seed = static_cast<std::uint32_t>(s.box_count + 1);
    ++s.box_count;
  };
  add(6.0f, -3.5f, 0.f, 6.1f, 3.5f, 2.6f);   // front wall
  add(-1.f, 3.0f, 0.f, 6.1f, 3.1f, 2.6f);    // left wall
  add(-1.f, -3.1f, 0.f, 6.1f, -3.0f, 2.6f);  // right wall
  add(2.5f, 0.3f, 0.f, 3.0f, 0.8f, 0.5f);    // 0.5 m cube, left of centre
  add(3.5f, -1.0f, 0.f, 4.0f, -0.5f, 0.5f);  // 0.5 m cube, right of centre
  add(4.5f, 1.2f, 0.f, 4.8f, 1.5f, 2.6f);    // pillar
  add(4.0f, -2.9f, 0.f, 4.7f, -2.3f, 0.9f);  // cabinet at the right wall
  return s;
}

Eigen::Isometry3f stereo_demo_pose() {
  const cloud::RigidTransform t = cloud::optical_to_robot(cloud::Extrinsics{0.8f, deg_to_rad(2.f)});
  Eigen::Isometry3f iso = Eigen::Isometry3f::Identity();
  iso.linear() = t.R;
  iso.translation() = t.t;
  return iso;
}

// One job at a time: render_pair hands over the right view, renders the left, waits for `done`.
struct StereoRenderer::Worker {
  std::mutex m;
  std::condition_variable cv;
  bool has_job = false, done = false, quit = false, running = false;
  const Scene* scene = nullptr;
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  hal::ImageView view;
  std::uint64_t frame = 0;
  std::thread thread;
};

StereoRenderer::StereoRenderer() = default;
StereoRenderer::StereoRenderer(StereoRenderer&&) noexcept = default;
StereoRenderer& StereoRenderer::operator=(StereoRenderer&&) noexcept = default;

StereoRenderer::~StereoRenderer() {
  if (!worker_) return;
  {
    std::lock_guard<std::mutex> lock(worker_->m);
    worker_->quit = true;
  }
  worker_->cv.notify_all();
  worker_->thread.join();
}

void StereoRenderer::start_worker() {
  if (worker_) return;
  worker_ = std::make_unique<Worker>();
  Worker* w = worker_.get();
  w->thread = std::thread([this, w] {
    std::unique_lock<std::mutex> lock(w->m);
    w->running = true;
    w->cv.notify_all();
    for (;;) {
      w->cv.wait(lock, [w] { return w->has_job || w->quit; });
      if (w->quit) return;
      w->has_job = false;
      lock.unlock();
      render_view(*w->scene, w->pose, w->view, 1, w->frame);
      lock.lock();
      w->done = true;
      w->cv.notify_all();
    }
  });
  // Wait until the thread runs, so whatever a new thread allocates as it starts happens here, at
  // start, not during the first frames (the allocation guard counts every thread).
  std::unique_lock<std::mutex> lock(w->m);
  w->cv.wait(lock, [w] { return w->running; });
}

void StereoRenderer::init(const PinholeCamera& camera) {
  camera_ = camera;
  ray_x_.resize(camera.width);
  ray_y_.resize(camera.height);
  for (std::uint32_t u = 0; u < camera.width; ++u) ray_x_[u] = (static_cast<float>(u) - camera.cx) / camera.fx;
  for (std::uint32_t v = 0; v < camera.height; ++v) ray_y_[v] = (static_cast<float>(v) - camera.cy) / camera.fy;
}

const PinholeCamera& StereoRenderer::camera() const { return camera_; }

StereoRenderer::Hit StereoRenderer::cast(const Scene& scene, const Eigen::Vector3f& o, const Eigen::Vector3f& d) const {
  Hit h{kInf, kNoSurface};
  if (d.z() < 0.f) {
    const float t = (scene.floor_z_m - o.z()) / d.z();
    if (t > 0.f) h = Hit{t, kFloorSurface};
  } else if (scene.has_ceiling && d.z() > 0.f) {
    const float t = (scene.ceiling_z_m - o.z()) / d.z();
    if (t > 0.f) h = Hit{t, kCeilingSurface};
  }
  const std::size_t n = std::min(scene.box_count, Scene::kMaxBoxes);
  for (std::size_t i = 0; i < n; ++i) {
    const Box& b = scene.boxes[i].box;
    float t_near = -kInf, t_far = h.t;
    int face = 0;
    bool miss = false;
    for (int k = 0; k < 3; ++k) {
      if (d[k] == 0.f) {
        if (o[k] < b.min_m[k] || o[k] > b.max_m[k]) miss = true;
        continue;
      }
      const float inv = 1.f / d[k];
      float t1 = (b.min_m[k] - o[k]) * inv, t2 = (b.max_m[k] - o[k]) * inv;
      int f = 2 * k;  // entering through the min face
      if (t1 > t2) {
        std::swap(t1, t2);
        f = 2 * k + 1;
      }
      if (t1 > t_near) {
        t_near = t1;
        face = f;
      }
      t_far = std::min(t_far, t2);
    }
    // A box around the camera (t_near <= 0) is ignored, as the synthetic room does.
    if (!miss && t_near > 0.f && t_near <= t_far && t_near < h.t) {
      h = Hit{t_near, kBoxSurfaceBase + static_cast<std::uint32_t>(8 * i + face)};
    }
  }
  if (h.surface != kNoSurface && h.t * d.norm() > scene.max_range_m) h = Hit{kInf, kNoSurface};
  return h;
}

float StereoRenderer::texture_strength(const Scene& scene, std::uint32_t surface, const Eigen::Vector3f& p) const {
  if (surface == kCeilingSurface) return scene.ceiling_texture_strength;
  if (surface == kFloorSurface) {
    const std::size_t n = std::min(scene.floor_patch_count, Scene::kMaxFloorPatches);
    for (std::size_t k = 0; k < n; ++k) {
      const FloorPatch& f = scene.floor_patches[k];
      if (p.x() >= f.min_x_m && p.x() <= f.max_x_m && p.y() >= f.min_y_m && p.y() <= f.max_y_m) return f.texture_strength;
    }
    return scene.floor_texture_strength;
  }
  return scene.boxes[(surface - kBoxSurfaceBase) / 8].texture_strength;
}

struct StereoRenderer::LatticeCache {
  Corners octave[kOctaves];
};

float StereoRenderer::texture(const Scene& scene, std::uint32_t surface, const Eigen::Vector3f& p,
                              float depth_m) const {
  LatticeCache cache;
  return texture(scene, surface, p, depth_m, cache);
}

float StereoRenderer::texture(const Scene& scene, std::uint32_t surface, const Eigen::Vector3f& p, float depth_m,
                              LatticeCache& cache) const {
  if (surface == kNoSurface) return 0.f;
  const float strength = texture_strength(scene, surface, p);
  float s = p.x(), t = p.y();  // floor and ceiling: world x, y
  if (surface >= kBoxSurfaceBase) {
    const int axis = static_cast<int>((surface - kBoxSurfaceBase) % 8) / 2;
    s = p[(axis + 1) % 3];
    t = p[(axis + 2) % 3];
  }
  const std::uint32_t seed = surface_seed(scene, surface);
  const float pixel_m = depth_m / camera_.fx;  // footprint of one pixel across the ray
  float cell = kCoarsestCell_m, sum = 0.f, weight2 = 0.f;
  for (int o = 0; o < kOctaves; ++o, cell *= 0.5f) {
    const float px = cell / pixel_m;
    // The coarsest octave always counts, so far surfaces keep some texture.
    const float w = o == 0 ? 1.f : std::clamp((px - kFadeStart_px) / (kFullCells_px - kFadeStart_px), 0.f, 1.f);
    if (w <= 0.f) break;  // finer octaves are smaller still
    const float inv = 1.f / cell;
    sum += w * (value_noise(s * inv, t * inv, seed + static_cast<std::uint32_t>(o) * 0x9E3779B9u, cache.octave[o]) - 0.5f);
    weight2 += w * w;
  }
  // Normalised by the octaves' combined amplitude so contrast does not drop with more octaves.
  const float g = 127.5f + 255.f * kContrast * strength * sum / std::sqrt(weight2);
  return std::clamp(g, 1.f, 255.f);
}

void StereoRenderer::render_view(const Scene& scene, const Eigen::Isometry3f& world_from_optical,
                                 hal::ImageView view, int eye, std::uint64_t frame) const {
  const Eigen::Matrix3f R = world_from_optical.linear();
  const Eigen::Vector3f o = world_from_optical.translation();
  const bool ideal = sensor_.ideal();
  const float gain = eye == 0 ? 1.f : sensor_.right_gain, offset = eye == 0 ? 0.f : sensor_.right_offset_dn;
  const float read2 = sensor_.read_noise_dn * sensor_.read_noise_dn;
  const float shot = sensor_.electrons_per_dn > 0.f ? 1.f / sensor_.electrons_per_dn : 0.f;
  const std::uint32_t stream = hash3(sensor_.seed, static_cast<std::uint32_t>(eye) + 1u, 0x51A7u);
  const auto frame32 = static_cast<std::uint32_t>(frame ^ (frame >> 32));
  LatticeCache cache;
  for (std::uint32_t v = 0; v < camera_.height; ++v) {
    std::uint8_t* row = view.data + v * view.stride;
    for (std::uint32_t u = 0; u < camera_.width; ++u) {
      const Eigen::Vector3f d = R * Eigen::Vector3f(ray_x_[u], ray_y_[v], 1.f);
      const Hit h = cast(scene, o, d);
      float g = h.surface == kNoSurface ? 0.f : texture(scene, h.surface, o + h.t * d, h.t, cache);
      if (!ideal) {
        g = g * gain + offset;
        const float sigma = std::sqrt(read2 + std::max(g, 0.f) * shot);
        g += sigma * gaussian(stream, frame32, v * camera_.width + u);
      }
      row[u] = static_cast<std::uint8_t>(std::clamp(g, 0.f, 255.f) + 0.5f);
    }
  }
}

void StereoRenderer::render_per_pixel(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical, float* out,
                                      bool strength) const {
  const Eigen::Matrix3f R = world_from_left_optical.linear();
  const Eigen::Vector3f o = world_from_left_optical.translation();
  for (std::uint32_t v = 0; v < camera_.height; ++v) {
    for (std::uint32_t u = 0; u < camera_.width; ++u) {
      const Eigen::Vector3f d = R * Eigen::Vector3f(ray_x_[u], ray_y_[v], 1.f);
      const Hit h = cast(scene, o, d);
      const float x = !strength ? h.t : h.surface == kNoSurface ? 0.f : texture_strength(scene, h.surface, o + h.t * d);
      out[static_cast<std::size_t>(v) * camera_.width + u] = h.surface == kNoSurface ? kNaN : x;
    }
  }
}

void StereoRenderer::count_box_pixels(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical,
                                      std::uint32_t step, float max_depth_m, std::uint32_t* counts) const {
  const std::size_t n = std::min(scene.box_count, Scene::kMaxBoxes);
  for (std::size_t i = 0; i < n; ++i) counts[i] = 0;
  if (step == 0) step = 1;
  const Eigen::Matrix3f R = world_from_left_optical.linear();
  const Eigen::Vector3f o = world_from_left_optical.translation();
  for (std::uint32_t v = step / 2; v < camera_.height; v += step) {
    for (std::uint32_t u = step / 2; u < camera_.width; u += step) {
      const Hit h = cast(scene, o, R * Eigen::Vector3f(ray_x_[u], ray_y_[v], 1.f));
      if (h.surface == kNoSurface || h.surface < kBoxSurfaceBase || !(h.t <= max_depth_m)) continue;
      const std::uint32_t box = (h.surface - kBoxSurfaceBase) / 8;
      if (box < n) ++counts[box];
    }
  }
}

void StereoRenderer::render_depth(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical,
                                  float* depth_m) const {
  render_per_pixel(scene, world_from_left_optical, depth_m, false);
}

void StereoRenderer::render_texture_strength(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical,
                                             float* strength) const {
  render_per_pixel(scene, world_from_left_optical, strength, true);
}

void StereoRenderer::render_pair(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical,
                                 hal::ImageView left, hal::ImageView right, std::uint64_t frame) const {
  auto fits = [this](const hal::ImageView& im) {
    return im.data != nullptr && im.format == hal::PixelFormat::kMono8 &&
           im.width == static_cast<int>(camera_.width) && im.height == static_cast<int>(camera_.height) &&
           im.stride >= camera_.width;
  };
  if (!fits(left) || !fits(right)) return;
  Eigen::Isometry3f world_from_right = world_from_left_optical;
  world_from_right.translation() += world_from_left_optical.linear() * Eigen::Vector3f(camera_.baseline_m, 0.f, 0.f);
  if (!worker_) {
    render_view(scene, world_from_left_optical, left, 0, frame);
    render_view(scene, world_from_right, right, 1, frame);
    return;
  }
  Worker& w = *worker_;
  {
    std::lock_guard<std::mutex> lock(w.m);
    w.scene = &scene;
    w.pose = world_from_right;
    w.view = right;
    w.frame = frame;
    w.has_job = true;
    w.done = false;
  }
  w.cv.notify_all();
  render_view(scene, world_from_left_optical, left, 0, frame);
  std::unique_lock<std::mutex> lock(w.m);
  w.cv.wait(lock, [&w] { return w.done; });
}

void StereoRenderer::render_disparity(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical,
                                      hal::ImageView disparity, float scale) const {
  if (disparity.data == nullptr || disparity.format != hal::PixelFormat::kDisparity16 ||
      disparity.width != static_cast<int>(camera_.width) || disparity.height != static_cast<int>(camera_.height) ||
      disparity.stride < 2u * camera_.width || !(scale > 0.f)) {
    return;
  }
  const Eigen::Matrix3f R = world_from_left_optical.linear();
  const Eigen::Vector3f o = world_from_left_optical.translation();
  const float fbs = camera_.fx * camera_.baseline_m * scale;
  for (std::uint32_t v = 0; v < camera_.height; ++v) {
    auto* row = reinterpret_cast<std::uint16_t*>(disparity.data + v * disparity.stride);
    for (std::uint32_t u = 0; u < camera_.width; ++u) {
      const Hit h = cast(scene, o, R * Eigen::Vector3f(ray_x_[u], ray_y_[v], 1.f));
      const float d = h.surface == kNoSurface ? 0.f : std::min(fbs / h.t + 0.5f, 65535.f);
      row[u] = static_cast<std::uint16_t>(d);
    }
  }
}

}  // namespace stereonav::sim
