# libFuzzer targets for the file readers (PCD + LZF, the map formats YAML, PGM, PNG) and the CAN decoders. Built only with clang and
# -DSTEREONAV_FUZZ=ON; otherwise this directory adds nothing.
option(STEREONAV_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(NOT STEREONAV_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(STATUS "STEREONAV_FUZZ is ON but ${CMAKE_CXX_COMPILER_ID} is not clang: no fuzz targets")
  return()
endif()

# The code under test gets its own copy compiled with coverage instrumentation
# (-fsanitize=fuzzer-no-link), so the product's stereonav_io keeps its normal flags.
get_filename_component(_io_dir "${CMAKE_CURRENT_SOURCE_DIR}/../../app" ABSOLUTE)
file(GLOB _fuzz_io_sources CONFIGURE_DEPENDS ${_io_dir}/io/*.cpp)
add_library(stereonav_io_fuzz STATIC ${_fuzz_io_sources})
target_include_directories(stereonav_io_fuzz PUBLIC ${_io_dir}/io/include)
find_package(ZLIB REQUIRED)
target_link_libraries(stereonav_io_fuzz PUBLIC stereonav_algo ZLIB::ZLIB PkgConfig::ZSTD PRIVATE stereonav_warnings)
target_compile_options(stereonav_io_fuzz PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=undefined)

foreach(_fuzz pcd_fuzz map_formats_fuzz)
  add_executable(${_fuzz} ${_fuzz}.cpp)
  target_link_libraries(${_fuzz} PRIVATE stereonav_io_fuzz stereonav_warnings)
  target_compile_options(${_fuzz} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(${_fuzz} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

# The CAN frame decoders and both motor drivers, instrumented like the io code above.
file(GLOB _fuzz_motor_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/hal/motor/*.cpp)
add_library(stereonav_hal_motor_fuzz STATIC ${_fuzz_motor_sources})
target_include_directories(stereonav_hal_motor_fuzz PUBLIC ${PROJECT_SOURCE_DIR}/hal/motor/include)
target_link_libraries(stereonav_hal_motor_fuzz PUBLIC stereonav_hal PRIVATE stereonav_warnings)
target_compile_options(stereonav_hal_motor_fuzz PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=undefined)
add_executable(can_decoders_fuzz can_decoders_fuzz.cpp)
target_link_libraries(can_decoders_fuzz PRIVATE stereonav_hal_motor_fuzz stereonav_warnings)
target_compile_options(can_decoders_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_link_options(can_decoders_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
