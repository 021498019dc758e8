find_package(GTest REQUIRED)
include(GoogleTest)

# Real clouds and maps shared beside the project (read by tests only; the product never needs them).
get_filename_component(STEREONAV_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

# stereonav_unit_test(NAME SOURCES a.cpp ... LIBS lib ...): one gtest binary, every test case
# registered with ctest under the label `unit`, the allocation guard linked in.
# LABELS: instead of `unit` (and `cross` when cross-compiled), e.g. `scenario` for a test that
# runs whole simulated runs: release host builds only, not under ASan or qemu (too slow there).
function(stereonav_unit_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} stereonav_alloc_guard stereonav_hal
                        GTest::gtest GTest::gtest_main stereonav_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE STEREONAV_SHARED_DATA="${STEREONAV_SHARED_DATA}")
  if(CMAKE_CROSSCOMPILING)
    # Under qemu each start costs ~0.5 s: one ctest entry per binary, no discovery at build time.
    target_compile_definitions(${name} PRIVATE STEREONAV_TEST_UNDER_EMULATION=1)
    add_test(NAME ${name} COMMAND ${name} --gtest_brief=1)
    set_tests_properties(${name} PROPERTIES LABELS "unit;cross" TIMEOUT 900)
    if(T_LABELS)
      set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
    endif()
  elseif(T_LABELS)
    gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 120)
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)
  endif()
endfunction()

add_subdirectory(unit)
add_subdirectory(fuzz)
add_subdirectory(package)
# Hardware-in-the-loop (a qemu VM with a real vcan bus: label `hil`) and the closed-loop scenario
# suite (label `scenario`): both part of `make test`.
foreach(_suite hil scenario)
  if(CMAKE_CROSSCOMPILING)
    break()  # the HIL VM runs an x86 kernel, the scenarios a host binary
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_suite}/CMakeLists.txt)
    add_subdirectory(${_suite})
  endif()
endforeach()
# `make demo` installs and builds only what the demo needs.
add_test(NAME make_demo_installs_only_what_the_demo_needs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_deps_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(make_demo_installs_only_what_the_demo_needs PROPERTIES LABELS unit)
# The README's examples as written, from an empty directory (a sim run among them: label scenario).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME readme_examples COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_examples_test.sh
                                        ${PROJECT_SOURCE_DIR}/README.md $<TARGET_FILE_DIR:stereonav>)
  set_tests_properties(readme_examples PROPERTIES LABELS scenario TIMEOUT 600)
endif()
if(STEREONAV_BUILD_BENCH)
  add_subdirectory(bench)
endif()
