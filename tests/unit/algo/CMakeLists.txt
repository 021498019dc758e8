foreach(t fixed_vector extrinsics point_filter voxel_grid filter_voxel_pass ransac_plane obstacle_split)
  stereonav_unit_test(test_${t} SOURCES test_${t}.cpp LIBS stereonav_algo)
endforeach()
stereonav_unit_test(test_core_pipeline SOURCES test_core_pipeline.cpp LIBS stereonav_algo stereonav_sim)

# algo/ may include only the C++ library and Eigen: no OpenCV, no OS headers, no hal/.
add_test(NAME algo_includes_only_cxx_and_eigen
         COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/algo -P ${CMAKE_CURRENT_SOURCE_DIR}/check_algo_includes.cmake)
set_tests_properties(algo_includes_only_cxx_and_eigen PROPERTIES LABELS unit)
