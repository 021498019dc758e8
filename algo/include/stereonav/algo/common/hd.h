// STEREONAV_HD marks per-element functions that the CPU stages and the CUDA kernels (cuda/) share,
// so host tests exercise the very code the GPU runs. Outside nvcc it expands to nothing and algo/
// stays plain C++17.
#pragma once

#include <cmath>

#if defined(__CUDACC__)
#define STEREONAV_HD __host__ __device__
#else
#define STEREONAV_HD
#endif

namespace stereonav::hd {

// |v| in both worlds: device code has fabsf (nvcc declares it); host code keeps std::fabs, which
// GCC turns into a mask in the vectorised loops.
STEREONAV_HD inline float abs(float v) {
#if defined(__CUDA_ARCH__)
  return fabsf(v);
#else
  return std::fabs(v);
#endif
}

}  // namespace stereonav::hd
