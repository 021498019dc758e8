# libFuzzer targets for the file readers (PCD + LZF, the map formats YAML, PGM, PNG), the CAN decoders, the
# config/board/scenario loaders, the calibration loader and the SocketCAN frame decoding. Built only with clang
# and -DSTEREONAV_FUZZ=ON; otherwise this directory adds nothing.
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
find_package(PNG REQUIRED)  # map images are read through libpng (app/io/png.cpp)
target_link_libraries(stereonav_io_fuzz PUBLIC stereonav_algo ZLIB::ZLIB PNG::PNG PkgConfig::ZSTD PRIVATE stereonav_warnings)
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

# The newer targets: each a libFuzzer executable over its own instrumented copy of the code under test.
function(stereonav_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} stereonav_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()
function(stereonav_fuzz_instrument lib)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
endfunction()

# The run config, board and scenario loaders (app/run: config, schema, scenario_file) over the
# instrumented io code; the embedded board/scenario texts and sim_world come uninstrumented.
set(_run_dir ${PROJECT_SOURCE_DIR}/app/run)
add_library(stereonav_run_config_fuzz STATIC ${_run_dir}/config.cpp ${_run_dir}/schema.cpp ${_run_dir}/scenario_file.cpp)
target_include_directories(stereonav_run_config_fuzz PUBLIC ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(stereonav_run_config_fuzz PUBLIC stereonav_io_fuzz stereonav_boards stereonav_sim
                      PRIVATE stereonav_warnings)
stereonav_fuzz_instrument(stereonav_run_config_fuzz)
stereonav_fuzz_target(config_files_fuzz stereonav_run_config_fuzz)

# The calibration loader and its checks (app/stereo), with OpenCV's FileStorage as the product links it.
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
set(_stereo_dir ${PROJECT_SOURCE_DIR}/app/stereo)
add_library(stereonav_calibration_fuzz STATIC ${_stereo_dir}/calibration_io.cpp ${_stereo_dir}/calibration.cpp)
target_include_directories(stereonav_calibration_fuzz PUBLIC ${_stereo_dir}/include)
target_include_directories(stereonav_calibration_fuzz SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(stereonav_calibration_fuzz PUBLIC ${OpenCV_LIBS} PRIVATE stereonav_warnings)
stereonav_fuzz_instrument(stereonav_calibration_fuzz)
stereonav_fuzz_target(calibration_fuzz stereonav_calibration_fuzz)

# The SocketCAN backend: frame conversion, error frames, the bus's receive/send paths.
set(_socketcan_dir ${PROJECT_SOURCE_DIR}/hal/socketcan)
add_library(stereonav_hal_socketcan_fuzz STATIC ${_socketcan_dir}/socketcan_bus.cpp ${_socketcan_dir}/socketcan_frames.cpp)
target_include_directories(stereonav_hal_socketcan_fuzz PUBLIC ${_socketcan_dir}/include)
target_link_libraries(stereonav_hal_socketcan_fuzz PUBLIC stereonav_hal PRIVATE stereonav_warnings)
stereonav_fuzz_instrument(stereonav_hal_socketcan_fuzz)
stereonav_fuzz_target(socketcan_frame_fuzz stereonav_hal_socketcan_fuzz)
