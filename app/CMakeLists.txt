# File formats users touch (PCD, ...): may allocate; used at load/save time, never in the loop.
file(GLOB _io_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
add_library(stereonav_io STATIC ${_io_sources})
add_library(stereonav::io ALIAS stereonav_io)
target_include_directories(stereonav_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_io PUBLIC stereonav_algo PRIVATE stereonav_warnings)
# PNG pictures and PNG map images (deflate).
find_package(ZLIB REQUIRED)
target_link_libraries(stereonav_io PRIVATE ZLIB::ZLIB)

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
target_link_libraries(stereonav_stereo PUBLIC stereonav_algo stereonav_hal ${OpenCV_LIBS} Threads::Threads PRIVATE stereonav_warnings)

# The run job (app/run_*.cpp: the loop, its config, the board compositions, the outputs) as a
# library, so tests/unit/app/run/ drives RunLoop in-process on fakes and an injected clock.
file(GLOB _run_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/run_*.cpp)
# json_writer.cpp: summary.json; the commands use it from here too.
list(APPEND _run_sources ${CMAKE_CURRENT_SOURCE_DIR}/json_writer.cpp)
add_library(stereonav_run STATIC ${_run_sources})
target_include_directories(stereonav_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stereonav_run PUBLIC stereonav_io stereonav_stereo stereonav_sim stereonav_algo
                      $<TARGET_NAME_IF_EXISTS:stereonav_camera>
                      $<TARGET_NAME_IF_EXISTS:stereonav_hal_motor>
                      $<TARGET_NAME_IF_EXISTS:stereonav_hal_socketcan>
                      $<TARGET_NAME_IF_EXISTS:stereonav_hal_gpiod>
                      $<TARGET_NAME_IF_EXISTS:stereonav_hal_fake>
                      $<TARGET_NAME_IF_EXISTS:stereonav_cuda>
                      $<TARGET_NAME_IF_EXISTS:stereonav_hal_systemd>
                      stereonav_hal stereonav_alloc_guard PRIVATE stereonav_warnings)

# The binary: every other app/*.cpp; each cmd_*.cpp registers its subcommand (command_registry.h).
file(GLOB _app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _app_sources ${_run_sources})
add_executable(stereonav ${_app_sources})
# Everything else comes with stereonav_run (its dependencies are PUBLIC).
target_link_libraries(stereonav PRIVATE stereonav_run stereonav_warnings)
install(TARGETS stereonav RUNTIME DESTINATION bin)
