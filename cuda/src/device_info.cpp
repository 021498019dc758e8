// available() and friends for the CUDA build: asks the runtime for a device.
#include <cuda_runtime_api.h>

#include <cstdio>

#include "stereonav/cuda/cuda.h"

namespace stereonav::cuda {

bool built_with_cuda() { return true; }

bool available(std::string* why) {
  int n = 0;
  const cudaError_t e = cudaGetDeviceCount(&n);
  if (e != cudaSuccess || n == 0) {
    if (why != nullptr) {
      *why = e != cudaSuccess ? std::string("no usable CUDA device: ") + cudaGetErrorString(e)
                              : std::string("no CUDA device");
    }
    cudaGetLastError();  // clear the sticky error of a failed query
    return false;
  }
  if (why != nullptr) why->clear();
  return true;
}

std::string device_summary() {
  std::string why;
  if (!available(&why)) return why;
  int dev = 0;
  cudaDeviceProp p{};
  if (cudaGetDevice(&dev) != cudaSuccess || cudaGetDeviceProperties(&p, dev) != cudaSuccess) {
    return "CUDA device properties unavailable";
  }
  int runtime = 0, driver = 0;
  cudaRuntimeGetVersion(&runtime);
  cudaDriverGetVersion(&driver);
  char buf[512];
  std::snprintf(buf, sizeof buf, "%.200s (sm_%d%d), %d SMs, %.1f GiB, runtime %d.%d, driver %d.%d", p.name, p.major,
                p.minor, p.multiProcessorCount, static_cast<double>(p.totalGlobalMem) / (1024.0 * 1024.0 * 1024.0),
                runtime / 1000, (runtime % 1000) / 10, driver / 1000, (driver % 1000) / 10);
  return buf;
}

}  // namespace stereonav::cuda
