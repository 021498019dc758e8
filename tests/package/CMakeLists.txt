# The installed CMake package, used by a separate project (tests/package/consumer). Not under
# sanitizers (the consumer is a plain build) nor cross builds (it is configured for the host).
if(NOT STEREONAV_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME package_consumer_builds_against_the_install
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/consumer)
  set_tests_properties(package_consumer_builds_against_the_install PROPERTIES LABELS unit TIMEOUT 300)
endif()
