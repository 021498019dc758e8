// The matchers on the simulated pair camera's realistic images (640x480 module: noise, eyes that
// differ, textures of every strength) against the renderer's exact depth: sgm is dense and within
// 3 % of the truth on textured surfaces, and weakly textured surfaces really are harder.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/core.hpp>

#include "sim_office.h"
#include "stereonav/sim/sim_camera.h"
#include "stereonav/stereo/disparity_matcher.h"
#include "stereonav/stereo/rectifier.h"

namespace stereonav::stereo {
namespace {

struct Score {
  double dense = 0.0;     // share of the scored pixels with a disparity
  double within3 = 0.0;   // share of the scored pixels within 3 % of the true depth
  double wrong = 0.0;     // share with a disparity more than 10 % off
  int pixels = 0;
};

struct Scores {
  Score strong, weak;
};

// Scores `kind` on frame `frame` of the module camera; pixels on surfaces of strength >= 0.5 are
// "strong", <= 0.1 "weak". Scored: a true depth the search reaches, seen by the right eye, 8 px
// away from the border.
Scores match_and_score(MatcherKind kind, std::uint64_t frame = 0) {
  const sim::PinholeCamera cam = test::module_camera();
  sim::StereoRenderer r;
  r.init(cam);
  r.set_sensor(sim::module_sensor());
  const sim::Scene scene = test::mixed_texture_office();
  const Eigen::Isometry3f pose = test::robot_camera_pose();
  const int w = static_cast<int>(cam.width), h = static_cast<int>(cam.height);
  cv::Mat left(h, w, CV_8U), right(h, w, CV_8U);
  r.render_pair(scene, pose, as_view(left), as_view(right), frame);
  std::vector<float> depth(static_cast<std::size_t>(w) * h), strength(depth.size());
  r.render_depth(scene, pose, depth.data());
  r.render_texture_strength(scene, pose, strength.data());

  MatcherConfig mc;  // as the sim board composes it (app/run/compose_sim.cpp)
  mc.kind = kind;
  mc.num_disparities = 128;
  mc.uniqueness_ratio = 25;
  mc.disp12_max_diff = -1;
  DisparityMatcher m;
  m.init(mc, w, h);
  m.compute(left, right);
  const cv::Mat& disp = m.disparity();

  const float fb = cam.fx * cam.baseline_m;
  Scores s;
  for (int v = 8; v < h - 8; ++v) {
    for (int u = 8; u < w - 8; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      const float z = depth[i], t = strength[i];
      if (!std::isfinite(z) || fb / z >= mc.num_disparities - 1 || u < static_cast<int>(fb / z) + 8) continue;
      Score* sc = t >= 0.5f ? &s.strong : (t <= 0.1f ? &s.weak : nullptr);
      if (sc == nullptr) continue;
      ++sc->pixels;
      const float d = static_cast<float>(disp.at<std::int16_t>(v, u)) / DisparityMatcher::kScale;
      if (!(d > 0.f)) continue;
      sc->dense += 1;
      const float err = std::fabs(fb / d - z) / z;
      sc->within3 += err <= 0.03f;
      sc->wrong += err > 0.10f;
    }
  }
  for (Score* sc : {&s.strong, &s.weak}) {
    if (sc->pixels == 0) continue;
    sc->dense /= sc->pixels;
    sc->within3 /= sc->pixels;
    sc->wrong /= sc->pixels;
  }
  std::printf("%s: strong %d px: dense %.3f within 3%% %.3f wrong %.3f | weak %d px: dense %.3f within 3%% %.3f wrong %.3f\n",
              to_string(kind), s.strong.pixels, s.strong.dense, s.strong.within3, s.strong.wrong, s.weak.pixels,
              s.weak.dense, s.weak.within3, s.weak.wrong);
  return s;
}

TEST(SimPairMatching, SgmIsDenseAndAccurateOnTexturedSurfaces) {
  const Scores s = match_and_score(MatcherKind::kSgm);
  ASSERT_GT(s.strong.pixels, 50000);
  EXPECT_GT(s.strong.within3, 0.90);
  EXPECT_LT(s.strong.wrong, 0.03);
}

TEST(SimPairMatching, WeaklyTexturedSurfacesAreHarder) {
  const Scores s = match_and_score(MatcherKind::kSgm);
  ASSERT_GT(s.weak.pixels, 50000);
  EXPECT_LT(s.weak.within3, s.strong.within3 - 0.2);
  EXPECT_GT(s.weak.wrong, 3.0 * s.strong.wrong);
}

TEST(SimPairMatching, FixedBmFindsTexturedSurfacesAndLosesWeakOnes) {
  const Scores s = match_and_score(MatcherKind::kFixedBm);
  EXPECT_GT(s.strong.within3, 0.70);
  EXPECT_LT(s.weak.dense, s.strong.dense - 0.2);
}

}  // namespace
}  // namespace stereonav::stereo
