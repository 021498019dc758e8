# One test binary per unit: test_<unit>.cpp. All link algo and the simulator (for synthetic inputs).
file(GLOB _algo_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(_src IN LISTS _algo_tests)
  get_filename_component(_name ${_src} NAME_WE)
  stereonav_unit_test(${_name} SOURCES ${_src} LIBS stereonav_algo stereonav_sim)
endforeach()

# algo/ may include only the C++ library and Eigen: no OpenCV, no OS headers, no hal/.
add_test(NAME algo_includes_only_cxx_and_eigen
         COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/algo -DROOM=algo/
                 "-DALLOW=^(stereonav/algo/|Eigen/|[a-z_]+$|c[a-z]+$)"
                 -P ${PROJECT_SOURCE_DIR}/tests/support/check_includes.cmake)
set_tests_properties(algo_includes_only_cxx_and_eigen PROPERTIES LABELS unit)
