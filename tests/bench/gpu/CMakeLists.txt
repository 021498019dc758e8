# The GPU benchmark: `stereonav process`'s JSON, --compute cuda|cpu, on a 1280×720 synthetic room or a
# PCD (make gpu-test runs it). Added from cuda/CMakeLists.txt with the GPU tests, in every build (the
# no-CUDA build runs it on the CPU), and not behind STEREONAV_BUILD_BENCH: it needs no Google Benchmark.
add_executable(stereonav_gpu_bench gpu_bench.cpp)
target_link_libraries(stereonav_gpu_bench PRIVATE stereonav_cuda stereonav_algo stereonav_sim stereonav_io
                      stereonav_hal stereonav_alloc_guard stereonav_warnings)
target_include_directories(stereonav_gpu_bench PRIVATE ${PROJECT_SOURCE_DIR}/app)  # out/stage_timing.h
# The semi-global matcher, CPU (SgmMatcher) against GPU (GpuSgm), on a rendered room (make gpu-test runs it).
add_executable(stereonav_gpu_sgm_bench sgm_gpu_bench.cpp)
target_link_libraries(stereonav_gpu_sgm_bench PRIVATE stereonav_cuda stereonav_stereo stereonav_sim stereonav_hal
                      stereonav_warnings)
target_include_directories(stereonav_gpu_sgm_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/stereo)  # the test room
