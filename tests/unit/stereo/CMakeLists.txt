# Tests for app/stereo (OpenCV front end): one binary per test_<unit>.cpp.
file(GLOB _stereo_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(_src IN LISTS _stereo_tests)
  get_filename_component(_name ${_src} NAME_WE)
  stereonav_unit_test(${_name} SOURCES ${_src} LIBS stereonav_stereo stereonav_sim stereonav_io)
endforeach()
