// The core pipeline's compute in the loop, for a disparity camera: a compute with a disparity entry
// (the CUDA build's GPU pipeline: process_disparity) takes the frames itself; one without (the stub
// build, where reprojection_on_gpu() is false) gets the cloud the loop reprojected on the CPU; a
// compute that dies mid-run leaves the CPU pipeline to perceive, and the robot drives on.
#include <gtest/gtest.h>

#include "run_rig.h"
#include "stereonav/cuda/gpu_pipeline.h"

namespace stereonav::app::test {
namespace {

// The rig with the fake compute in the loop, started and driving.
void drive_with_fake_compute(RunRig& r, bool disparity_entry) {
  r.use_fake_compute = true;
  r.compute.disparity_entry = disparity_entry;
  r.start();
  ASSERT_TRUE(r.drive_to_running()) << "perceived through the compute, the map filled";
}

TEST(RunCompute, ADisparityEntryTakesTheDisparityFrames) {
  RunRig r;
  ASSERT_NO_FATAL_FAILURE(drive_with_fake_compute(r, true));
  EXPECT_GT(r.compute.disparity_calls, 0u);
  EXPECT_EQ(r.compute.calls, 0u) << "the loop reprojected although the compute takes disparity";
  EXPECT_EQ(r.snap.perception.disparity_on_device, r.compute.disparity_calls);
  EXPECT_EQ(r.snap.perception.perceived, r.snap.perception.frames);
}

TEST(RunCompute, WithoutADisparityEntryTheLoopReprojectsOnTheCpu) {
  RunRig r;
  ASSERT_NO_FATAL_FAILURE(drive_with_fake_compute(r, false));
  EXPECT_GT(r.compute.calls, 0u);
  EXPECT_EQ(r.compute.disparity_calls, 0u);
  EXPECT_EQ(r.snap.perception.disparity_on_device, 0u);
}

TEST(RunCompute, TheStubBuildHasNoGpuReprojectionSoTheCudaComputeTakesClouds) {
  if (cuda::GpuPipeline::reprojection_on_gpu()) GTEST_SKIP() << "a CUDA build: the GPU reprojects";
  // compute: cuda on the stub: no device, the CPU pipeline runs and reprojects every frame.
  RunRig r;
  r.config.compute = "cuda";
  r.start();
  ASSERT_TRUE(r.drive_to_running());
  EXPECT_EQ(r.snap.perception.disparity_on_device, 0u);
  EXPECT_GT(r.snap.perception.perceived, 0u);
}

TEST(RunCompute, ADisparityEntryThatDiesFallsBackToTheCpu) {
  RunRig r;
  ASSERT_NO_FATAL_FAILURE(drive_with_fake_compute(r, true));
  const std::uint64_t perceived = r.snap.perception.perceived;
  r.compute.die = true;
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(r.step());
  EXPECT_TRUE(r.snap.on_cpu_fallback);
  EXPECT_EQ(r.snap.perception.compute_fallbacks, 1u);
  EXPECT_EQ(r.snap.perception.failed, 0u) << "the frame the device dropped was redone on the CPU";
  EXPECT_GT(r.snap.perception.perceived, perceived + 5);
  EXPECT_EQ(r.snap.state, RunState::kRunning);
}

}  // namespace
}  // namespace stereonav::app::test
