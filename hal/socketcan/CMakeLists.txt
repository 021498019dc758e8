# SocketCAN backend of hal::CanBus (Linux raw CAN sockets).
add_library(stereonav_hal_socketcan STATIC socketcan_bus.cpp socketcan_frames.cpp)
add_library(stereonav::hal_socketcan ALIAS stereonav_hal_socketcan)
target_include_directories(stereonav_hal_socketcan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_hal_socketcan PUBLIC stereonav_hal PRIVATE stereonav_warnings)
