# File formats users touch (PCD, ...): may allocate; used at load/save time, never in the loop.
file(GLOB _io_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
add_library(stereonav_io STATIC ${_io_sources})
add_library(stereonav::io ALIAS stereonav_io)
target_include_directories(stereonav_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_io PUBLIC stereonav_algo PRIVATE stereonav_warnings)
# PNG pictures and PNG map images (deflate).
find_package(ZLIB REQUIRED)
target_link_libraries(stereonav_io PRIVATE ZLIB::ZLIB)

add_executable(stereonav
  main.cpp
  cli_args.cpp
  json_writer.cpp
  cmd_process.cpp
  cmd_synth.cpp
  cmd_plan.cpp
  cmd_synth_map.cpp
  plan_picture.cpp
)
target_link_libraries(stereonav PRIVATE stereonav_io stereonav_sim stereonav_algo stereonav_hal
                      stereonav_alloc_guard stereonav_warnings)
install(TARGETS stereonav RUNTIME DESTINATION bin)
