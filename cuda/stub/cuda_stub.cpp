// The no-CUDA build of stereonav_cuda: the same API, nothing runs. available() is false with
// "built without CUDA", so the app falls back to the CPU pipeline with that message.
#include "stereonav/cuda/cuda.h"
#include "stereonav/cuda/gpu_pipeline.h"
#include "stereonav/cuda/gpu_sgm.h"

namespace stereonav::cuda {
namespace {
constexpr const char* kWhy = "built without CUDA (configure with -DSTEREONAV_CUDA=ON and nvcc installed)";
}  // namespace

bool built_with_cuda() { return false; }

bool available(std::string* why) {
  if (why != nullptr) *why = kWhy;
  return false;
}

std::string device_summary() { return kWhy; }

struct GpuPipeline::Impl {
  pipeline::CoreConfig cfg;
  std::string error = kWhy;
  pipeline::CoreFrame frame;
  GpuFrameStats gstats;
};

GpuPipeline::GpuPipeline(const pipeline::CoreConfig& c, std::size_t) : impl_(new Impl) { impl_->cfg = c; }
GpuPipeline::~GpuPipeline() = default;
bool GpuPipeline::ready() const { return false; }
const std::string& GpuPipeline::error() const { return impl_->error; }
const pipeline::CoreConfig& GpuPipeline::config() const { return impl_->cfg; }
const pipeline::CoreFrame& GpuPipeline::frame() const { return impl_->frame; }
const GpuFrameStats& GpuPipeline::gpu_stats() const { return impl_->gstats; }
GpuPipeline::PinnedInput GpuPipeline::pinned_input() { return PinnedInput{}; }
Status GpuPipeline::process(cloud::CloudView, const cloud::RigidTransform&, pipeline::StageTimer*) { return Status::kInvalidArgument; }
Status GpuPipeline::process_disparity(const float*, std::size_t, std::uint32_t, std::uint32_t, const cloud::ReprojectParams&,
                                      const cloud::RigidTransform&, pipeline::StageTimer*) {
  return Status::kInvalidArgument;
}
bool GpuPipeline::reprojection_on_gpu() { return false; }

// GpuSgm: refusals and sizes as in the CUDA build (gpu_sgm_limits.cpp); init() always fails.
struct GpuSgm::Impl {
  GpuSgmConfig cfg;
  std::string error = kWhy;
};
GpuSgm::GpuSgm() : impl_(new Impl) {}
GpuSgm::~GpuSgm() = default;
bool GpuSgm::init(const GpuSgmConfig& c, int width, int height) {
  impl_->cfg = c;
  const std::string why = refusal(c, width, height);
  impl_->error = why.empty() ? std::string("gpu sgm: ") + kWhy : why;
  return false;
}
bool GpuSgm::ready() const { return false; }
const std::string& GpuSgm::error() const { return impl_->error; }
const GpuSgmConfig& GpuSgm::config() const { return impl_->cfg; }
float GpuSgm::last_device_ms() const { return 0.0f; }
Status GpuSgm::compute(const std::uint8_t*, std::size_t, const std::uint8_t*, std::size_t, std::int16_t*, std::size_t) {
  return Status::kInvalidArgument;
}

}  // namespace stereonav::cuda
