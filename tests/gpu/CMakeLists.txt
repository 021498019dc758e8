# GPU tests (ctest label `gpu`): the CUDA pipeline against the CPU reference. Each test skips
# cleanly (GTEST_SKIP) when no CUDA device answers, so `ctest -L gpu` passes on a machine without
# one; in the no-CUDA build they skip too (the stub reports "built without CUDA").
add_executable(test_gpu_pipeline test_gpu_pipeline.cpp)
target_link_libraries(test_gpu_pipeline PRIVATE stereonav_cuda stereonav_algo stereonav_sim stereonav_alloc_guard
                      stereonav_hal GTest::gtest GTest::gtest_main stereonav_warnings)
gtest_discover_tests(test_gpu_pipeline PROPERTIES LABELS gpu DISCOVERY_TIMEOUT 120)
