stereonav_unit_test(test_alloc_guard SOURCES test_alloc_guard.cpp)
stereonav_unit_test(test_clock SOURCES test_clock.cpp)

# hal/ is below algo, app, cuda and board: it includes only stereonav/hal/ and platform headers
# (a deny list: no other stereonav/ header, no quoted path into another folder).
set(_hal_rule -DROOM=hal/ "-DALLOW=^stereonav/hal/" "-DDENY=^stereonav/")
add_test(NAME hal_includes_nothing_above_it
         COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/hal ${_hal_rule}
                 -P ${PROJECT_SOURCE_DIR}/tests/support/check_includes.cmake)
# The same check on a file that includes what hal must not: it has to fail, naming each include.
add_test(NAME hal_includes_check_refuses_a_bad_include
         COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/include_check_bad
                 ${_hal_rule} -P ${PROJECT_SOURCE_DIR}/tests/support/check_includes.cmake)
set_tests_properties(hal_includes_nothing_above_it hal_includes_check_refuses_a_bad_include PROPERTIES LABELS unit)
set_tests_properties(hal_includes_check_refuses_a_bad_include PROPERTIES
  PASS_REGULAR_EXPRESSION "includes headers it may not.*stereonav/algo/control/setpoint_gate.h.*run/loop.h.*stereonav/sim/sim_odrive.h")

# One folder per backend (tests/unit/hal/<backend>/CMakeLists.txt), as in hal/.
file(GLOB _hal_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_dir IN LISTS _hal_test_dirs)
  if(IS_DIRECTORY ${_dir} AND EXISTS ${_dir}/CMakeLists.txt)
    add_subdirectory(${_dir})
  endif()
endforeach()
