# GPU tests (ctest label `gpu`): the CUDA pipeline against the CPU reference. Each test skips
# cleanly (GTEST_SKIP) when no CUDA device answers, so `ctest -L gpu` passes on a machine without
# one; in the no-CUDA build they skip too (the stub reports "built without CUDA").
add_executable(test_gpu_pipeline test_gpu_pipeline.cpp)
target_link_libraries(test_gpu_pipeline PRIVATE stereonav_cuda stereonav_algo stereonav_sim stereonav_alloc_guard
                      stereonav_hal GTest::gtest GTest::gtest_main stereonav_warnings)
gtest_discover_tests(test_gpu_pipeline PROPERTIES LABELS gpu DISCOVERY_TIMEOUT 120)

# GpuSgm against the CPU SgmMatcher (app/stereo), on rendered pairs and the shared Middlebury pair.
get_filename_component(_shared_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)  # as tests/CMakeLists.txt
add_executable(test_gpu_sgm test_gpu_sgm.cpp)
target_link_libraries(test_gpu_sgm PRIVATE stereonav_cuda stereonav_stereo stereonav_sim stereonav_alloc_guard
                      stereonav_hal GTest::gtest GTest::gtest_main stereonav_warnings)
target_include_directories(test_gpu_sgm PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/tests/unit/stereo)
target_compile_definitions(test_gpu_sgm PRIVATE STEREONAV_SHARED_DATA="${_shared_data}")
gtest_discover_tests(test_gpu_sgm PROPERTIES LABELS gpu DISCOVERY_TIMEOUT 120)
