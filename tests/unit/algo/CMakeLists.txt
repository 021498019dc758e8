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

# Status is [[nodiscard]]: a dropped result does not compile (the fixture checked, it does).
foreach(_case dropped handled)
  set(_def "")
  if(_case STREQUAL handled)
    set(_def -DHANDLED)
  endif()
  add_test(NAME algo_${_case}_status_compiles
           COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only -Werror=unused-result ${_def}
                   -I${PROJECT_SOURCE_DIR}/algo/include ${CMAKE_CURRENT_SOURCE_DIR}/nodiscard/drops_status.cpp)
  set_tests_properties(algo_${_case}_status_compiles PROPERTIES LABELS unit)
endforeach()
set_tests_properties(algo_dropped_status_compiles PROPERTIES WILL_FAIL TRUE)
