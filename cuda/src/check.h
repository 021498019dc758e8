// Internal to cuda/: launch-error checks. Every kernel launch is followed by STEREONAV_CUDA_LAUNCHED(),
// which returns the launch's error from the enclosing launch_… function.
#pragma once

#include <cuda_runtime_api.h>

#define STEREONAV_CUDA_LAUNCHED()                       \
  do {                                                  \
    const cudaError_t launch_err_ = cudaGetLastError(); \
    if (launch_err_ != cudaSuccess) return launch_err_; \
  } while (0)

#define STEREONAV_CUDA_TRY(expr)                  \
  do {                                            \
    const cudaError_t try_err_ = (expr);          \
    if (try_err_ != cudaSuccess) return try_err_; \
  } while (0)
