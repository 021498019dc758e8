// GpuSgm: host-side orchestration of the matcher's stage kernels (sgm_launch.h) on one stream.
// Compiled by the C++ compiler against the CUDA runtime API; the kernels are in sgm.cu.
#include "stereonav/cuda/gpu_sgm.h"

#include <cuda_runtime_api.h>

#include <cstring>

#include "check.h"
#include "sgm_launch.h"
#include "stereonav/cuda/cuda.h"

namespace stereonav::cuda {

namespace px = stereo::sgm_pixel;

struct GpuSgm::Impl {
  GpuSgmConfig cfg;
  detail::SgmDims dims{0, 0, 0};
  std::string error = "not initialised";
  bool ready = false;
  float last_ms = 0.0f;

  cudaStream_t stream = nullptr;
  cudaEvent_t ev_begin = nullptr, ev_end = nullptr;
  std::uint8_t *d_left = nullptr, *d_right = nullptr;
  std::uint32_t *d_census_l = nullptr, *d_census_r = nullptr;
  std::uint8_t* d_cost = nullptr;
  std::int16_t *d_sums = nullptr, *d_right_disp = nullptr, *d_raw = nullptr, *d_out = nullptr, *d_p2_lut = nullptr;
  std::uint8_t *h_left = nullptr, *h_right = nullptr;  // pinned
  std::int16_t* h_out = nullptr;

  struct Buffer {
    void** ptr;
    std::size_t bytes;
  };
  cudaError_t create();
  cudaError_t enqueue_frame();  // h_left/h_right -> h_out, on the stream (then synchronise)
  void release();
};

cudaError_t GpuSgm::Impl::create() {
  int devices = 0;
  STEREONAV_CUDA_TRY(cudaGetDeviceCount(&devices));
  if (devices == 0) return cudaErrorNoDevice;
  STEREONAV_CUDA_TRY(cudaStreamCreateWithFlags(&stream, cudaStreamNonBlocking));
  STEREONAV_CUDA_TRY(cudaEventCreate(&ev_begin));
  STEREONAV_CUDA_TRY(cudaEventCreate(&ev_end));
  const std::size_t n = static_cast<std::size_t>(dims.width) * static_cast<std::size_t>(dims.height);
  const std::size_t vol = n * static_cast<std::size_t>(dims.nd);
  // Exactly GpuSgm::device_bytes (gpu_sgm_limits.cpp) and host_bytes.
  const Buffer device[] = {{reinterpret_cast<void**>(&d_left), n},
                           {reinterpret_cast<void**>(&d_right), n},
                           {reinterpret_cast<void**>(&d_census_l), 4 * n},
                           {reinterpret_cast<void**>(&d_census_r), 4 * n},
                           {reinterpret_cast<void**>(&d_cost), vol},
                           {reinterpret_cast<void**>(&d_sums), 2 * vol},
                           {reinterpret_cast<void**>(&d_right_disp), 2 * n},
                           {reinterpret_cast<void**>(&d_raw), 2 * n},
                           {reinterpret_cast<void**>(&d_out), 2 * n},
                           {reinterpret_cast<void**>(&d_p2_lut), 2 * 256}};
  for (const Buffer& b : device) STEREONAV_CUDA_TRY(cudaMalloc(b.ptr, b.bytes));
  const Buffer host[] = {{reinterpret_cast<void**>(&h_left), n},
                         {reinterpret_cast<void**>(&h_right), n},
                         {reinterpret_cast<void**>(&h_out), 2 * n}};
  for (const Buffer& b : host) STEREONAV_CUDA_TRY(cudaMallocHost(b.ptr, b.bytes));
  std::int16_t lut[256];
  for (int g = 0; g < 256; ++g) lut[g] = static_cast<std::int16_t>(px::adapted_p2(cfg.p1, cfg.p2, cfg.p2_gradient_k, g));
  // On the stream (a non-blocking one does not wait for the legacy stream's copies).
  STEREONAV_CUDA_TRY(cudaMemcpyAsync(d_p2_lut, lut, sizeof lut, cudaMemcpyHostToDevice, stream));
  std::memset(h_left, 0, n);
  std::memset(h_right, 0, n);
  // One frame of zeros: kernels that the runtime loads lazily load now, not in the first compute().
  STEREONAV_CUDA_TRY(enqueue_frame());
  return cudaStreamSynchronize(stream);
}

cudaError_t GpuSgm::Impl::enqueue_frame() {
  const std::size_t n = static_cast<std::size_t>(dims.width) * static_cast<std::size_t>(dims.height);
  STEREONAV_CUDA_TRY(cudaEventRecord(ev_begin, stream));
  STEREONAV_CUDA_TRY(cudaMemcpyAsync(d_left, h_left, n, cudaMemcpyHostToDevice, stream));
  STEREONAV_CUDA_TRY(cudaMemcpyAsync(d_right, h_right, n, cudaMemcpyHostToDevice, stream));
  STEREONAV_CUDA_TRY(detail::launch_sgm_census(d_left, d_right, dims, cfg.census, d_census_l, d_census_r, stream));
  STEREONAV_CUDA_TRY(detail::launch_sgm_costs(d_census_l, d_census_r, dims, d_cost, stream));
  // The directions one after the other on the stream: each adds into the sums (the first writes).
  for (int k = 0; k < cfg.paths; ++k) {
    int dx = 0, dy = 0;
    px::path_direction(cfg.paths, k, &dx, &dy);
    STEREONAV_CUDA_TRY(
        detail::launch_sgm_paths(d_left, d_cost, dims, dx, dy, cfg.p1, cfg.p2, d_p2_lut, k > 0, d_sums, stream));
  }
  STEREONAV_CUDA_TRY(detail::launch_sgm_right_disparity(d_sums, dims, d_right_disp, stream));
  STEREONAV_CUDA_TRY(detail::launch_sgm_select(d_sums, dims, cfg.uniqueness_ratio, d_raw, stream));
  STEREONAV_CUDA_TRY(detail::launch_sgm_lr_check(d_right_disp, dims, cfg.disp12_max_diff, d_raw, stream));
  const std::int16_t* result = d_raw;
  if (cfg.median) {
    STEREONAV_CUDA_TRY(detail::launch_sgm_median(d_raw, dims, d_out, stream));
    result = d_out;
  }
  STEREONAV_CUDA_TRY(cudaMemcpyAsync(h_out, result, n * sizeof(std::int16_t), cudaMemcpyDeviceToHost, stream));
  return cudaEventRecord(ev_end, stream);
}

void GpuSgm::Impl::release() {
  // Teardown only; errors are ignored (nothing can be done about them here).
  for (void* p : {static_cast<void*>(d_left), static_cast<void*>(d_right), static_cast<void*>(d_census_l),
                  static_cast<void*>(d_census_r), static_cast<void*>(d_cost), static_cast<void*>(d_sums),
                  static_cast<void*>(d_right_disp), static_cast<void*>(d_raw), static_cast<void*>(d_out),
                  static_cast<void*>(d_p2_lut)}) {
    if (p != nullptr) cudaFree(p);
  }
  for (void* p : {static_cast<void*>(h_left), static_cast<void*>(h_right), static_cast<void*>(h_out)}) {
    if (p != nullptr) cudaFreeHost(p);
  }
  if (ev_begin != nullptr) cudaEventDestroy(ev_begin);
  if (ev_end != nullptr) cudaEventDestroy(ev_end);
  if (stream != nullptr) cudaStreamDestroy(stream);
  *this = Impl{};
}

GpuSgm::GpuSgm() : impl_(new Impl) {}
GpuSgm::~GpuSgm() { impl_->release(); }

bool GpuSgm::init(const GpuSgmConfig& c, int width, int height) {
  impl_->release();
  impl_->cfg = c;
  const std::string why = refusal(c, width, height);
  if (!why.empty()) {
    impl_->error = why;
    return false;
  }
  std::string no_device;
  if (!available(&no_device)) {
    impl_->error = "gpu sgm: " + no_device;
    return false;
  }
  impl_->dims = detail::SgmDims{width, height, c.num_disparities};
  const cudaError_t e = impl_->create();
  if (e != cudaSuccess) {
    const detail::SgmDims dims = impl_->dims;
    impl_->release();
    impl_->cfg = c;
    impl_->dims = dims;
    impl_->error = std::string("gpu sgm: init failed (") + std::to_string(device_bytes(c, width, height) >> 20) +
                   " MiB of device memory): " + cudaGetErrorString(e);
    cudaGetLastError();  // clear a sticky launch error
    return false;
  }
  impl_->error.clear();
  impl_->ready = true;
  return true;
}

bool GpuSgm::ready() const { return impl_->ready; }
const std::string& GpuSgm::error() const { return impl_->error; }
const GpuSgmConfig& GpuSgm::config() const { return impl_->cfg; }
float GpuSgm::last_device_ms() const { return impl_->last_ms; }

Status GpuSgm::compute(const std::uint8_t* left, std::size_t left_stride, const std::uint8_t* right,
                       std::size_t right_stride, std::int16_t* out, std::size_t out_stride) {
  Impl& m = *impl_;
  const std::size_t w = static_cast<std::size_t>(m.dims.width);
  if (!m.ready || left == nullptr || right == nullptr || out == nullptr || left_stride < w || right_stride < w ||
      out_stride < w) {
    return Status::kInvalidArgument;
  }
  for (int y = 0; y < m.dims.height; ++y) {
    const std::size_t r = static_cast<std::size_t>(y);
    std::memcpy(m.h_left + r * w, left + r * left_stride, w);
    std::memcpy(m.h_right + r * w, right + r * right_stride, w);
  }
  cudaError_t e = m.enqueue_frame();
  if (e == cudaSuccess) e = cudaStreamSynchronize(m.stream);
  if (e == cudaSuccess) e = cudaEventElapsedTime(&m.last_ms, m.ev_begin, m.ev_end);
  if (e != cudaSuccess) {
    m.ready = false;
    m.error = std::string("gpu sgm: frame failed: ") + cudaGetErrorString(e);  // allocates, once: the matcher stops
    return Status::kInvalidArgument;
  }
  for (int y = 0; y < m.dims.height; ++y) {
    const std::size_t r = static_cast<std::size_t>(y);
    std::memcpy(out + r * out_stride, m.h_out + r * w, w * sizeof(std::int16_t));
  }
  return Status::kOk;
}

}  // namespace stereonav::cuda
