# replay:<dir>: recorded PNG pairs / disparity images played back as a camera. zlib for inflate
# (the PNG decoder here allocates nothing per frame; app/io's PNG code is above hal/).
find_package(ZLIB REQUIRED)
add_library(stereonav_hal_replay STATIC replay_camera.cpp png_decoder.cpp)
target_include_directories(stereonav_hal_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stereonav_hal_replay PUBLIC stereonav_hal PRIVATE ZLIB::ZLIB stereonav_warnings)
