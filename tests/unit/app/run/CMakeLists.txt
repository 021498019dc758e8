# RunLoop in-process: the simulator board's parts (its FakeClock, SimCamera, OdriveDrive on the
# fake CAN network) with test wrappers that break frames, fail the core pipeline, record the drive.
file(GLOB _run_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(_src IN LISTS _run_tests)
  get_filename_component(_name ${_src} NAME_WE)
  stereonav_unit_test(${_name} SOURCES ${_src} LIBS stereonav_run)
endforeach()
