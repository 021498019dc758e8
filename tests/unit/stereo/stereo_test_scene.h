// A synthetic stereo scene of known geometry for the stereo front-end tests: a closed room with
// boxes, rendered by sim::StereoRenderer as an exactly rectified 1280x720 pair, plus the matching
// camera's depth truth. The matching calibration is in stereo_test_calibration.h.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "stereonav/hal/camera.h"
#include "stereonav/sim/stereo_renderer.h"

namespace stereonav::test {

inline sim::Scene stereo_test_room() { return sim::stereo_demo_room(); }
inline Eigen::Isometry3f stereo_test_pose() { return sim::stereo_demo_pose(); }

// The default camera scaled to `width` pixels (height 9/16 of it, odd sizes kept), seeing the same
// room: for tests at several image sizes.
inline sim::PinholeCamera scaled_camera(int width) {
  sim::PinholeCamera cam;
  const float s = static_cast<float>(width) / static_cast<float>(cam.width);
  cam.width = static_cast<std::uint32_t>(width);
  cam.height = static_cast<std::uint32_t>(width * 9 / 16);
  cam.fx = cam.fy = cam.fx * s;
  cam.cx = (static_cast<float>(cam.width) - 1.f) / 2.f;
  cam.cy = (static_cast<float>(cam.height) - 1.f) / 2.f;
  return cam;
}

// A rendered pair with its truth (depth per left pixel, NaN = nothing hit).
struct RenderedPair {
  hal::ImageBuffer left, right;
  std::vector<float> depth;
};

inline RenderedPair render_test_pair(const sim::PinholeCamera& cam, const sim::Scene& scene = stereo_test_room(),
                                     const Eigen::Isometry3f& pose = stereo_test_pose()) {
  sim::StereoRenderer r;
  r.init(cam);
  RenderedPair p;
  const int w = static_cast<int>(cam.width), h = static_cast<int>(cam.height);
  p.left.allocate(w, h, hal::PixelFormat::kMono8);
  p.right.allocate(w, h, hal::PixelFormat::kMono8);
  p.depth.assign(static_cast<std::size_t>(w) * h, 0.f);
  r.render_pair(scene, pose, p.left.view(), p.right.view());
  r.render_depth(scene, pose, p.depth.data());
  return p;
}

}  // namespace stereonav::test
