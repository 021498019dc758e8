stereonav_unit_test(test_alloc_guard SOURCES test_alloc_guard.cpp)
stereonav_unit_test(test_clock SOURCES test_clock.cpp)

# One folder per backend (tests/unit/hal/<backend>/CMakeLists.txt), as in hal/.
file(GLOB _hal_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_dir IN LISTS _hal_test_dirs)
  if(IS_DIRECTORY ${_dir} AND EXISTS ${_dir}/CMakeLists.txt)
    add_subdirectory(${_dir})
  endif()
endforeach()
