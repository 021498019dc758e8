# The scenario suite (ctest label `scenario`): each case runs the real `stereonav run --board sim`
# on a bundled scenario as a child process and checks summary.json and the state log. Release
# builds only in `make test` (the host-debug preset runs label `unit`).
add_executable(test_scenarios test_scenarios.cpp)
target_link_libraries(test_scenarios PRIVATE stereonav_io stereonav_algo stereonav_alloc_guard stereonav_hal
                      GTest::gtest GTest::gtest_main stereonav_warnings)
target_include_directories(test_scenarios PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_scenarios PRIVATE STEREONAV_BIN="$<TARGET_FILE:stereonav>")
add_dependencies(test_scenarios stereonav)
# 300 s: the two pair-mode runs of SecondRunUsesTheRecordedMapOfTheFirst take 160 s on two busy cores.
gtest_discover_tests(test_scenarios PROPERTIES LABELS scenario TIMEOUT 300 DISCOVERY_TIMEOUT 120)

# The recording of a sim run (--record), read by @mcap/core and checked against Foxglove's schemas.
add_test(NAME RecordedRun.ReadByMcapCoreWithFoxgloveSchemas
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/recorded_run_test.sh $<TARGET_FILE:stereonav> ${CMAKE_CURRENT_BINARY_DIR}/recorded-run)
set_tests_properties(RecordedRun.ReadByMcapCoreWithFoxgloveSchemas PROPERTIES LABELS scenario SKIP_RETURN_CODE 77 TIMEOUT 400)

# The live view of a sim run (--live), watched by @foxglove/ws-protocol clients, one of them slow.
add_test(NAME LiveView.FoxgloveClientsReceiveTheTopicsASlowOneIsDroppedFor
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/live_view_test.sh $<TARGET_FILE:stereonav> ${CMAKE_CURRENT_BINARY_DIR}/live-view)
set_tests_properties(LiveView.FoxgloveClientsReceiveTheTopicsASlowOneIsDroppedFor PROPERTIES LABELS scenario SKIP_RETURN_CODE 77 TIMEOUT 400)
