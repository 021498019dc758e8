# Tests for app/: the JSON writer, the option parser, and the stereonav binary run end to end.
stereonav_unit_test(test_json_writer SOURCES test_json_writer.cpp ${PROJECT_SOURCE_DIR}/app/out/json_writer.cpp)
target_include_directories(test_json_writer PRIVATE ${PROJECT_SOURCE_DIR}/app)

stereonav_unit_test(test_cli_args SOURCES test_cli_args.cpp ${PROJECT_SOURCE_DIR}/app/cli/cli_args.cpp)
target_include_directories(test_cli_args PRIVATE ${PROJECT_SOURCE_DIR}/app)

# test_<command>_command.cpp run the real executable as a child process: it must be built first.
stereonav_runnable_path(_stereonav_bin stereonav)  # under qemu when cross-compiled
file(GLOB _command_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*_command.cpp)
foreach(_src IN LISTS _command_tests)
  get_filename_component(_name ${_src} NAME_WE)
  # Replay records and replays whole sim runs, and `stereo` matches 1280x720 pairs: minutes each
  # under ASan or qemu, seconds in release (where they run); the matchers' own tests run under both.
  set(_labels "")
  if(_name STREQUAL "test_replay_command" OR _name STREQUAL "test_stereo_command")
    set(_labels LABELS scenario)
  endif()
  stereonav_unit_test(${_name} SOURCES ${_src} LIBS stereonav_io stereonav_algo stereonav_sim ${_labels})
  target_compile_definitions(${_name} PRIVATE STEREONAV_BIN="${_stereonav_bin}")
  add_dependencies(${_name} stereonav)
endforeach()

# The run job in-process (RunLoop on the simulator board's parts, fakes and its simulated clock).
add_subdirectory(run)

# The run's MCAP recorder (app/out/recorder.h): ring, writer thread, counted drops.
stereonav_unit_test(test_recorder SOURCES test_recorder.cpp LIBS stereonav_out)
target_include_directories(test_recorder PRIVATE ${PROJECT_SOURCE_DIR}/app)
