# Tests for app/io: the PCD reader/writer and the LZF codec under it.
file(GLOB _io_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(_src IN LISTS _io_tests)
  get_filename_component(_name ${_src} NAME_WE)
  stereonav_unit_test(${_name} SOURCES ${_src} LIBS stereonav_io)
endforeach()
# The MCAP test decompresses the chunks itself and checks CRCs.
find_package(ZLIB REQUIRED)
target_link_libraries(test_mcap_writer PRIVATE PkgConfig::ZSTD ZLIB::ZLIB)

# The shared-data rule (tests/support/shared_data.h), checked on one binary that needs the data:
# with the data missing, the tests skip on a developer's machine and FAIL when CI is set.
if(NOT CMAKE_CROSSCOMPILING)
  set(_missing "${CMAKE_CURRENT_BINARY_DIR}/no-shared-data-here")
  add_test(NAME SharedData.MissingFailsUnderCi
           COMMAND ${CMAKE_COMMAND} -E env CI=true STEREONAV_SHARED_DATA=${_missing}
                   $<TARGET_FILE:test_pcd> --gtest_filter=PcdSharedFiles.*)
  set_tests_properties(SharedData.MissingFailsUnderCi PROPERTIES LABELS unit WILL_FAIL TRUE)
  add_test(NAME SharedData.MissingSkipsOutsideCi
           COMMAND ${CMAKE_COMMAND} -E env --unset=CI STEREONAV_SHARED_DATA=${_missing}
                   $<TARGET_FILE:test_pcd> --gtest_filter=PcdSharedFiles.*)
  set_tests_properties(SharedData.MissingSkipsOutsideCi PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "SKIPPED.*shared data not found")
endif()

# The same writer read by a real client: the @mcap/core npm package's indexed reader.
add_executable(mcap_sample mcap_sample.cpp)
target_link_libraries(mcap_sample PRIVATE stereonav_io stereonav_warnings)
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME McapWriter.ReadByMcapCoreIndexedReader
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mcap_reader_test.sh $<TARGET_FILE:mcap_sample>
                   ${CMAKE_CURRENT_BINARY_DIR}/npm-mcap)
  set_tests_properties(McapWriter.ReadByMcapCoreIndexedReader PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 400)
endif()
