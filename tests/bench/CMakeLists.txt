# Benchmarks (ctest label `bench`, not part of `make test`; run with `make bench`).
# The simulated pair camera's render time beside the matchers' (a timing binary without Google
# Benchmark; build the target to run it).
add_executable(bench_sim_camera EXCLUDE_FROM_ALL bench_sim_camera.cpp)
target_include_directories(bench_sim_camera PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(bench_sim_camera PRIVATE stereonav_stereo stereonav_sim stereonav_warnings)

find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: benchmarks not built")
  return()
endif()

add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE stereonav_algo stereonav_sim stereonav_io stereonav_alloc_guard
                      benchmark::benchmark stereonav_warnings)
target_compile_definitions(bench_core PRIVATE STEREONAV_SHARED_DATA="${STEREONAV_SHARED_DATA}")
add_test(NAME bench_core COMMAND bench_core --benchmark_min_time=0.2)
set_tests_properties(bench_core PROPERTIES LABELS bench)

add_executable(bench_plan bench_plan.cpp)
target_link_libraries(bench_plan PRIVATE stereonav_algo stereonav_sim stereonav_io benchmark::benchmark stereonav_warnings)
target_compile_definitions(bench_plan PRIVATE STEREONAV_SHARED_DATA="${STEREONAV_SHARED_DATA}")
add_test(NAME bench_plan COMMAND bench_plan --benchmark_min_time=0.2)
set_tests_properties(bench_plan PROPERTIES LABELS bench)

add_executable(bench_teb bench_teb.cpp)
target_link_libraries(bench_teb PRIVATE stereonav_algo benchmark::benchmark stereonav_warnings)
add_test(NAME bench_teb COMMAND bench_teb --benchmark_min_time=0.2)
set_tests_properties(bench_teb PROPERTIES LABELS bench)

# Side by side with PCL in one process, when libpcl-dev is installed. Found through pkg-config:
# PCL's CMake package drags in VTK (and its MPI targets), which we do not need.
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(PCL_PC QUIET IMPORTED_TARGET pcl_segmentation pcl_filters pcl_sample_consensus pcl_common)
endif()
if(PCL_PC_FOUND)
  # Not part of the default build (PCL's headers are slow to compile): `make bench` builds it.
  add_executable(bench_vs_pcl EXCLUDE_FROM_ALL bench_vs_pcl.cpp)
  target_link_libraries(bench_vs_pcl PRIVATE stereonav_algo stereonav_sim stereonav_io stereonav_alloc_guard
                        PkgConfig::PCL_PC stereonav_warnings)
  target_compile_definitions(bench_vs_pcl PRIVATE STEREONAV_SHARED_DATA="${STEREONAV_SHARED_DATA}")
  add_test(NAME bench_vs_pcl COMMAND bench_vs_pcl)
  set_tests_properties(bench_vs_pcl PROPERTIES LABELS bench)
else()
  message(STATUS "PCL not found: the side-by-side benchmark bench_vs_pcl is not built (apt-get install libpcl-dev)")
endif()

# The distance transform beside OpenCV's exact one, when libopencv-dev is installed (make bench).
if(PKG_CONFIG_FOUND)
  pkg_check_modules(OPENCV_PC QUIET IMPORTED_TARGET opencv4)
endif()
if(OPENCV_PC_FOUND)
  add_executable(bench_vs_opencv EXCLUDE_FROM_ALL bench_vs_opencv.cpp)
  target_link_libraries(bench_vs_opencv PRIVATE stereonav_algo stereonav_sim stereonav_io PkgConfig::OPENCV_PC
                        stereonav_warnings)
  target_compile_definitions(bench_vs_opencv PRIVATE STEREONAV_SHARED_DATA="${STEREONAV_SHARED_DATA}")
  # The semi-global matcher beside OpenCV StereoSGBM 3-way (make bench, or build the target).
  add_executable(bench_sgm_vs_sgbm EXCLUDE_FROM_ALL bench_sgm_vs_sgbm.cpp)
  target_link_libraries(bench_sgm_vs_sgbm PRIVATE stereonav_stereo stereonav_sim stereonav_alloc_guard stereonav_warnings)
  # Disparity -> voxels: ours fused and two-step beside OpenCV reprojectImageTo3D + PCL's chain.
  if(PCL_PC_FOUND)
    add_executable(bench_disparity_vs_pcl EXCLUDE_FROM_ALL bench_disparity_vs_pcl.cpp)
    target_link_libraries(bench_disparity_vs_pcl PRIVATE stereonav_algo stereonav_sim stereonav_alloc_guard
                          PkgConfig::PCL_PC PkgConfig::OPENCV_PC stereonav_warnings)
  endif()
else()
  message(STATUS "OpenCV not found: bench_vs_opencv is not built (apt-get install libopencv-dev)")
endif()
