# Tests for board/sim: one binary per test_<unit>.cpp (test_sim_rig drives the rig with the real OdriveDrive).
file(GLOB _sim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(_src IN LISTS _sim_tests)
  get_filename_component(_name ${_src} NAME_WE)
  stereonav_unit_test(${_name} SOURCES ${_src} LIBS stereonav_sim stereonav_hal_motor)
endforeach()
