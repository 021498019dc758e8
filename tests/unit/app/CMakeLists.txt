# Tests for app/: the JSON writer, the option parser, and the stereonav binary run end to end.
stereonav_unit_test(test_json_writer SOURCES test_json_writer.cpp ${PROJECT_SOURCE_DIR}/app/json_writer.cpp)
target_include_directories(test_json_writer PRIVATE ${PROJECT_SOURCE_DIR}/app)

stereonav_unit_test(test_cli_args SOURCES test_cli_args.cpp ${PROJECT_SOURCE_DIR}/app/cli_args.cpp)
target_include_directories(test_cli_args PRIVATE ${PROJECT_SOURCE_DIR}/app)

# Runs the real executable as a child process: it must be built first.
stereonav_unit_test(test_process_command SOURCES test_process_command.cpp LIBS stereonav_io)
target_compile_definitions(test_process_command PRIVATE STEREONAV_BIN="$<TARGET_FILE:stereonav>")
add_dependencies(test_process_command stereonav)

stereonav_unit_test(test_plan_command SOURCES test_plan_command.cpp LIBS stereonav_io stereonav_algo)
target_compile_definitions(test_plan_command PRIVATE STEREONAV_BIN="$<TARGET_FILE:stereonav>")
add_dependencies(test_plan_command stereonav)
