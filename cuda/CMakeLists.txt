# cuda/: the GPU path for Jetson (docs/cuda.md). stereonav_cuda always exists, so the app can link it
# unconditionally: with STEREONAV_CUDA_ENABLED (cmake/stereonav_cuda_option.cmake, included from the
# top level) it holds the kernels, otherwise a stub whose available() says "built without CUDA".
set(_cuda_public ${CMAKE_CURRENT_SOURCE_DIR}/include)

if(STEREONAV_CUDA_ENABLED)
  find_package(CUDAToolkit REQUIRED)
  # Options the top level adds for every language (the sanitizers) are gcc's, not nvcc's: here they
  # apply to C++ sources only (the kernels' host stubs are not instrumented).
  get_property(_dir_opts DIRECTORY PROPERTY COMPILE_OPTIONS)
  set(_cxx_only "")
  foreach(_o IN LISTS _dir_opts)
    list(APPEND _cxx_only "$<$<COMPILE_LANGUAGE:CXX>:${_o}>")
  endforeach()
  set_property(DIRECTORY PROPERTY COMPILE_OPTIONS "${_cxx_only}")
  add_library(stereonav_cuda STATIC
    src/reproject.cu src/filter_voxel.cu src/voxel_hash.cu src/ransac.cu src/sgm.cu
    src/gpu_pipeline.cpp src/gpu_sgm.cpp src/gpu_sgm_limits.cpp src/device_info.cpp)
  # Device code is C++17 within CUDA 11.4's API (JetPack 5, Xavier) although CUDA 13 builds it here.
  set_target_properties(stereonav_cuda PROPERTIES CUDA_STANDARD 17 CUDA_STANDARD_REQUIRED ON
                        CUDA_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
  target_compile_options(stereonav_cuda PRIVATE
    # --fmad=false: no fused multiply-add contraction, so the shared per-point math rounds as on the
    # host and voxel indices (hence counts) match the CPU exactly.
    # --expt-relaxed-constexpr: std::numeric_limits<float>::quiet_NaN() in shared per-pixel code.
    $<$<COMPILE_LANGUAGE:CUDA>:--fmad=false --expt-relaxed-constexpr --extended-lambda -Xcompiler=-Wall,-Wextra
                               -Werror=all-warnings>)
  # The disparity kernel calls algo's reproject_pixel (STEREONAV_HD in algo/cloud/reproject.h).
  target_compile_definitions(stereonav_cuda PRIVATE STEREONAV_REPROJECT_ON_GPU=1)
  target_link_libraries(stereonav_cuda PUBLIC stereonav_algo PRIVATE CUDA::cudart_static)
  # The C++ side (orchestration) gets the project's warnings; nvcc's host pass gets them above.
  set_source_files_properties(src/gpu_pipeline.cpp src/gpu_sgm.cpp src/gpu_sgm_limits.cpp src/device_info.cpp PROPERTIES
                              COMPILE_OPTIONS "-Wall;-Wextra;-Werror;-Wshadow;-Wnon-virtual-dtor")
else()
  add_library(stereonav_cuda STATIC stub/cuda_stub.cpp src/gpu_sgm_limits.cpp)
  target_link_libraries(stereonav_cuda PUBLIC stereonav_algo PRIVATE stereonav_warnings)
endif()
add_library(stereonav::cuda ALIAS stereonav_cuda)
target_include_directories(stereonav_cuda PUBLIC ${_cuda_public} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(stereonav_cuda PUBLIC STEREONAV_HAVE_CUDA=$<BOOL:${STEREONAV_CUDA_ENABLED}>)

if(STEREONAV_BUILD_TESTS)
  # Host tests of the shared per-element code (label unit) and GPU tests (label gpu: they skip
  # cleanly without a device). Added from here so the tests folder needs no CUDA knowledge.
  find_package(GTest REQUIRED)  # imported targets are per directory: tests/ found its own
  include(GoogleTest)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/unit/cuda ${CMAKE_CURRENT_BINARY_DIR}/tests_unit)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/gpu ${CMAKE_CURRENT_BINARY_DIR}/tests_gpu)
  # The benchmark (stereonav_gpu_bench) links app, sim and hal: it lives with the benchmarks, so
  # that cuda/ itself depends on algo only (the cuda_includes_only_algo test).
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/bench/gpu ${PROJECT_BINARY_DIR}/tests/bench/gpu)
endif()
