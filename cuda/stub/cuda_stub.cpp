// The no-CUDA build of stereonav_cuda: the same API, nothing runs. available() is false with
// "built without CUDA", so the app falls back to the CPU pipeline with that message.
#include "stereonav/cuda/cuda.h"
#include "stereonav/cuda/gpu_pipeline.h"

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

}  // namespace stereonav::cuda
