# app/: one room per kind. io/ and stereo/ are libraries with public headers under
# <room>/include/stereonav/<room>/; the app-internal rooms (out/, run/, cli/, cmd/) are included from
# app/ as "<room>/<file>.h".

# File formats users touch (PCD, ...): may allocate; used at load/save time, never in the loop.
file(GLOB _io_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
add_library(stereonav_io STATIC ${_io_sources})
add_library(stereonav::io ALIAS stereonav_io)
target_include_directories(stereonav_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/io/include)
target_link_libraries(stereonav_io PUBLIC stereonav_algo PRIVATE stereonav_warnings)
# PNG pictures (our writer: deflate through zlib) and PNG map images (read through libpng).
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
target_link_libraries(stereonav_io PRIVATE ZLIB::ZLIB PNG::PNG)
# MCAP recordings: zstd-compressed chunks (Debian libzstd-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)
target_link_libraries(stereonav_io PRIVATE PkgConfig::ZSTD)

# The stereo front end (OpenCV): calibration files, rectification, disparity, and the hand-off to
# algo's reprojection. app/stereo/*.cpp, public headers in app/stereo/include/stereonav/stereo/.
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs)
# The fixed-buffer block matcher runs a second worker thread (older glibc needs -pthread for it).
find_package(Threads REQUIRED)
file(GLOB _stereo_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stereo/*.cpp)
add_library(stereonav_stereo STATIC ${_stereo_sources})
add_library(stereonav::stereo ALIAS stereonav_stereo)
target_include_directories(stereonav_stereo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/stereo/include)
target_include_directories(stereonav_stereo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(stereonav_stereo PUBLIC stereonav_algo stereonav_hal ${OpenCV_LIBS} Threads::Threads PRIVATE stereonav_io stereonav_warnings)

# What commands and the run job write for people: summary JSON, plan pictures, stage timings.
file(GLOB _out_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/out/*.cpp)
add_library(stereonav_out STATIC ${_out_sources})
target_include_directories(stereonav_out PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stereonav_out PUBLIC stereonav_io stereonav_algo stereonav_hal PRIVATE stereonav_warnings)
# The live view's WebSocket server (out/live_server.cpp): Boost.Beast and Asio, header-only
# (Debian libboost-dev); its network thread needs -pthread; its allocations are counted by the guard.
find_package(Boost 1.71 REQUIRED)
target_link_libraries(stereonav_out PRIVATE Boost::boost Threads::Threads)

# The version and `git describe`, regenerated at every build (only rewritten when they change).
set(_version_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(stereonav_version_gen
                  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${_version_cpp} -DVERSION=${PROJECT_VERSION}
                          -P ${PROJECT_SOURCE_DIR}/cmake/stereonav_version.cmake
                  BYPRODUCTS ${_version_cpp} VERBATIM)
execute_process(COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${_version_cpp} -DVERSION=${PROJECT_VERSION}
                        -P ${PROJECT_SOURCE_DIR}/cmake/stereonav_version.cmake)  # exists before the first build
add_library(stereonav_version STATIC ${_version_cpp})
add_dependencies(stereonav_version stereonav_version_gen)
target_include_directories(stereonav_version PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# The run job (app/run/: the loop, its config, the board compositions, the outputs) as a library,
# so tests/unit/app/run/ drives RunLoop in-process on fakes and an injected clock.
file(GLOB _run_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/run/*.cpp)
add_library(stereonav_run STATIC ${_run_sources})
target_include_directories(stereonav_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stereonav_run PUBLIC stereonav_out stereonav_io stereonav_stereo stereonav_boards stereonav_sim stereonav_algo
                      $<TARGET_NAME_IF_EXISTS:stereonav_camera>
                      $<TARGET_NAME_IF_EXISTS:stereonav_hal_motor>
                      $<TARGET_NAME_IF_EXISTS:stereonav_hal_socketcan>
                      $<TARGET_NAME_IF_EXISTS:stereonav_hal_gpiod>
                      $<TARGET_NAME_IF_EXISTS:stereonav_hal_fake>
                      $<TARGET_NAME_IF_EXISTS:stereonav_cuda>
                      $<TARGET_NAME_IF_EXISTS:stereonav_hal_systemd>
                      stereonav_hal stereonav_alloc_guard stereonav_version PRIVATE stereonav_warnings)

# The binary: cli/ (entry, options, the command registry) and cmd/ (each file registers one
# subcommand through cli/command_registry.h, so they are linked as objects, never from an archive).
file(GLOB _app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cmd/*.cpp)
add_executable(stereonav ${_app_sources})
target_include_directories(stereonav PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Everything else comes with stereonav_run (its dependencies are PUBLIC).
target_link_libraries(stereonav PRIVATE stereonav_run stereonav_warnings)
install(TARGETS stereonav RUNTIME DESTINATION bin)
