// The host API of cuda/ in every build: without CUDA (stub) or without a device it reports why,
// refuses frames, and leaves the caller free to fall back to the CPU pipeline.
#include <gtest/gtest.h>

#include <string>

#include "stereonav/cuda/cuda.h"
#include "stereonav/cuda/gpu_pipeline.h"

namespace stereonav {
namespace {

TEST(CudaApi, AvailableExplainsWhyNot) {
  std::string why = "unchanged";
  const bool ok = cuda::available(&why);
  if (!cuda::built_with_cuda()) {
    EXPECT_FALSE(ok);
    EXPECT_NE(why.find("built without CUDA"), std::string::npos) << why;
  } else if (ok) {
    EXPECT_TRUE(why.empty());
  } else {
    EXPECT_FALSE(why.empty());
    EXPECT_NE(why, "unchanged");
  }
  EXPECT_FALSE(cuda::device_summary().empty());
}

TEST(CudaApi, PipelineWithoutDeviceRefusesFramesWithAReason) {
  if (cuda::available()) GTEST_SKIP() << "a CUDA device is present (covered by the gpu tests)";
  cuda::GpuPipeline p(pipeline::CoreConfig{}, 1000);
  EXPECT_FALSE(p.ready());
  EXPECT_FALSE(p.error().empty());
  const float x[1] = {1.0f};
  const cloud::CloudView v{x, x, x, 1, 1, 1};
  EXPECT_EQ(p.process(v, cloud::RigidTransform{}), Status::kInvalidArgument);
  EXPECT_EQ(p.frame().voxels.size(), 0u);
  EXPECT_EQ(p.pinned_input().capacity, 0u);
}

}  // namespace
}  // namespace stereonav
