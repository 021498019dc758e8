// The stereo front end on a synthetic 1280x720 pair of known geometry: accuracy and coverage (the
// issue's acceptance numbers), zero allocations in our stages, timings from the injected clock.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "stereo_test_calibration.h"
#include "stereo_test_scene.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/stereo/stereo_pipeline.h"

namespace stereonav::stereo {
namespace {

struct Accuracy {
  double valid_fraction = 0;     // valid points / pixels
  double within_3pc = 0;         // of valid points, those within 3 % of the true depth
};

Accuracy accuracy(const cloud::PointCloud& cloud, const std::vector<float>& truth) {
  std::size_t valid = 0, good = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float z = cloud.z()[i];
    if (!std::isfinite(z)) continue;
    ++valid;
    const float t = truth[i];
    if (std::isfinite(t) && std::fabs(z - t) <= 0.03f * t) ++good;
  }
  return {static_cast<double>(valid) / cloud.size(), valid ? static_cast<double>(good) / valid : 0.0};
}

class SyntheticPair : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { pair_ = new test::RenderedPair(test::render_test_pair(sim::PinholeCamera{})); }
  static void TearDownTestSuite() {
    delete pair_;
    pair_ = nullptr;
  }
  static test::RenderedPair* pair_;
};
test::RenderedPair* SyntheticPair::pair_ = nullptr;

TEST_F(SyntheticPair, IdentityCalibrationRectifiesToTheSameCamera) {
  StereoPipeline p;
  p.init(test::calibration_for(sim::PinholeCamera{}), StereoPipelineConfig{});
  const RectifiedGeometry& g = p.geometry();
  EXPECT_NEAR(g.f_px, 700.0, 1e-6);
  EXPECT_NEAR(g.cx_px, 639.5, 1e-6);
  EXPECT_NEAR(g.cy_px, 359.5, 1e-6);
  EXPECT_NEAR(g.baseline_m, 0.12, 1e-6);
}

void expect_acceptance(MatcherKind kind, const test::RenderedPair& pair) {
  StereoPipelineConfig cfg;
  cfg.matcher.kind = kind;
  StereoPipeline p;
  p.init(test::calibration_for(sim::PinholeCamera{}), cfg);
  cloud::PointCloud cloud(p.points_capacity());
  ASSERT_EQ(p.process(pair.left.view(), pair.right.view(), cloud), Status::kOk);
  ASSERT_EQ(cloud.width(), 1280u);
  ASSERT_EQ(cloud.height(), 720u);
  const Accuracy a = accuracy(cloud, pair.depth);
  std::printf("%s: valid %.4f of pixels, %.4f of valid within 3%%\n", to_string(kind), a.valid_fraction,
              a.within_3pc);
  EXPECT_GE(a.valid_fraction, 0.60);  // issue 4: points for at least 60 % of the pixels
  EXPECT_GE(a.within_3pc, 0.95);      // issue 4: >= 95 % of points within 3 % of the true depth
  EXPECT_EQ(p.last_stats().valid_points, static_cast<std::size_t>(a.valid_fraction * cloud.size() + 0.5));
}

TEST_F(SyntheticPair, BlockMatchingMeetsTheAcceptanceNumbers) { expect_acceptance(MatcherKind::kBm, *pair_); }
TEST_F(SyntheticPair, Sgbm3WayMeetsTheAcceptanceNumbers) { expect_acceptance(MatcherKind::kSgbm3Way, *pair_); }
TEST_F(SyntheticPair, FixedBlockMatcherMeetsTheAcceptanceNumbers) { expect_acceptance(MatcherKind::kFixedBm, *pair_); }
TEST_F(SyntheticPair, SemiGlobalMatcherMeetsTheAcceptanceNumbers) { expect_acceptance(MatcherKind::kSgm, *pair_); }

}  // namespace
}  // namespace stereonav::stereo

namespace stereonav::stereo {
namespace {

StereoCalibration distorted_for(const sim::PinholeCamera& cam) {
  StereoCalibration c = test::calibration_for(cam);
  c.D1 = {-0.05, 0.01, 0, 0, 0};
  c.D2 = c.D1;
  return c;
}

TEST_F(SyntheticPair, RectifyAndReprojectNeverAllocatePerFrame) {
  StereoPipeline p;
  p.init(distorted_for(sim::PinholeCamera{}), StereoPipelineConfig{});
  cloud::PointCloud cloud(p.points_capacity());
  ASSERT_EQ(p.process(pair_->left.view(), pair_->right.view(), cloud), Status::kOk);  // warm-up
  for (int frame = 0; frame < 3; ++frame) {
    hal::alloc_guard::ProcessScope rectify_guard;
    ASSERT_TRUE(p.rectify(pair_->left.view(), pair_->right.view()));
    EXPECT_EQ(rectify_guard.allocations(), 0u);
    p.match();
    hal::alloc_guard::ProcessScope reproject_guard;
    ASSERT_EQ(p.reproject(cloud), Status::kOk);
    EXPECT_EQ(reproject_guard.allocations(), 0u);
  }
}

// The allocation-free path: rectify -> stereonav's block matcher (+ speckle filter) -> reproject.
TEST_F(SyntheticPair, AWholeFrameWithTheFixedBlockMatcherNeverAllocates) {
  StereoPipelineConfig cfg;
  cfg.matcher.kind = MatcherKind::kFixedBm;
  StereoPipeline p;
  p.init(distorted_for(sim::PinholeCamera{}), cfg);
  cloud::PointCloud cloud(p.points_capacity());
  hal::alloc_guard::ProcessScope guard;  // the first frame too: everything was sized at init
  for (int frame = 0; frame < 3; ++frame) {
    ASSERT_EQ(p.process(pair_->left.view(), pair_->right.view(), cloud), Status::kOk);
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(p.last_stats().valid_points, cloud.size() / 2);
}

TEST_F(SyntheticPair, AWholeFrameWithTheSemiGlobalMatcherNeverAllocates) {
  StereoPipelineConfig cfg;
  cfg.matcher.kind = MatcherKind::kSgm;
  cfg.matcher.threads = 2;  // the workers are started at init
  StereoPipeline p;
  p.init(distorted_for(sim::PinholeCamera{}), cfg);
  cloud::PointCloud cloud(p.points_capacity());
  hal::alloc_guard::ProcessScope guard;  // the first frame too: everything was sized at init
  for (int frame = 0; frame < 2; ++frame) {
    ASSERT_EQ(p.process(pair_->left.view(), pair_->right.view(), cloud), Status::kOk);
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(p.last_stats().valid_points, cloud.size() / 2);
}

// The finding recorded in docs/stereo.md: OpenCV's StereoBM and StereoSGBM allocate inside
// compute() on every call, even with the matcher object and the output kept across frames. If a
// later OpenCV stops doing so this fails: then update the docs and assert zero for the whole frame.
TEST_F(SyntheticPair, OpenCvMatchersAllocateInsideCompute) {
  for (MatcherKind kind : {MatcherKind::kBm, MatcherKind::kSgbm3Way}) {
    StereoPipelineConfig cfg;
    cfg.matcher.kind = kind;
    StereoPipeline p;
    p.init(test::calibration_for(sim::PinholeCamera{}), cfg);
    ASSERT_TRUE(p.rectify(pair_->left.view(), pair_->right.view()));
    p.match();
    hal::alloc_guard::ProcessScope guard;
    p.match();
    std::printf("%s: %llu allocations per compute()\n", to_string(kind),
                static_cast<unsigned long long>(guard.allocations()));
    EXPECT_GT(guard.allocations(), 0u);
  }
}

TEST_F(SyntheticPair, TimingsComeFromTheInjectedClock) {
  // A clock that advances 1 ms per reading: each stage reads it twice (start, end).
  class StepClock final : public hal::Clock {
   public:
    std::int64_t now_ns() const override { return t_ += 1'000'000; }

   private:
    mutable std::int64_t t_ = 0;
  } clock;
  StereoPipeline p;
  p.init(test::calibration_for(sim::PinholeCamera{}), StereoPipelineConfig{}, &clock);
  cloud::PointCloud cloud(p.points_capacity());
  StereoTimings t;
  ASSERT_EQ(p.process(pair_->left.view(), pair_->right.view(), cloud, &t), Status::kOk);
  EXPECT_EQ(t.rectify_ns, 1'000'000);
  EXPECT_EQ(t.disparity_ns, 1'000'000);
  EXPECT_EQ(t.reproject_ns, 1'000'000);
  EXPECT_EQ(t.total_ns, 3'000'000);
}

TEST_F(SyntheticPair, RefusesASmallCloudAndWrongViews) {
  StereoPipeline p;
  p.init(test::calibration_for(sim::PinholeCamera{}), StereoPipelineConfig{});
  cloud::PointCloud small(100);
  EXPECT_EQ(p.process(pair_->left.view(), pair_->right.view(), small), Status::kCapacityExceeded);
  EXPECT_EQ(small.overflow(), 1u);
  cloud::PointCloud cloud(p.points_capacity());
  hal::ImageBuffer tiny(64, 48, hal::PixelFormat::kMono8);
  EXPECT_EQ(p.process(tiny.view(), tiny.view(), cloud), Status::kInvalidArgument);
}

TEST_F(SyntheticPair, ACameraDisparityFrameIsReprojectedDirectly) {
  const sim::PinholeCamera cam;
  sim::StereoRenderer r;
  r.init(cam);
  hal::ImageBuffer disp(static_cast<int>(cam.width), static_cast<int>(cam.height), hal::PixelFormat::kDisparity16);
  r.render_disparity(test::stereo_test_room(), test::stereo_test_pose(), disp.view(), 16.f);
  StereoPipeline p;
  p.init(test::calibration_for(cam), StereoPipelineConfig{});
  cloud::PointCloud cloud(p.points_capacity());
  hal::StereoFrame frame;
  frame.disparity = disp.view();
  ASSERT_EQ(p.process(frame, cloud), Status::kOk);
  std::size_t checked = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float t = pair_->depth[i];
    if (!std::isfinite(t) || t > 20.f) continue;
    // Exact disparity rounded to 1/16 px: depth within d/16 relative of the truth.
    ASSERT_NEAR(cloud.z()[i], t, t * t / (700.f * 0.12f) / 16.f + 1e-4f) << i;
    ++checked;
  }
  EXPECT_GT(checked, cloud.size() * 9 / 10);
}

}  // namespace
}  // namespace stereonav::stereo
