// Whether the CUDA path can run here. Host-only: no CUDA types, safe to include from any C++ file.
// The no-CUDA build links a stub whose available() is false ("built without CUDA"), so the app can
// fall back to the CPU pipeline with a clear message either way.
#pragma once

#include <string>

namespace stereonav::cuda {

// True when this build has the kernels and a CUDA device answers. Otherwise false, and `why` (when
// given) says which: "built without CUDA", or the CUDA runtime's error (e.g. no device).
bool available(std::string* why = nullptr);

// True when this binary was built with the CUDA kernels (STEREONAV_CUDA found nvcc).
bool built_with_cuda();

// A one-line description of the device in use ("Orin (sm_87), 16 SMs, ..."), or why none.
std::string device_summary();

}  // namespace stereonav::cuda
