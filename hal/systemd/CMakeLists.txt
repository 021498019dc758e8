# systemd's notify protocol (READY=1, WATCHDOG=1) spoken directly over a Unix datagram socket:
# no libsystemd dependency, and so nothing extra in the arm64 sysroot.
add_library(stereonav_hal_systemd STATIC sd_notify.cpp)
add_library(stereonav::hal_systemd ALIAS stereonav_hal_systemd)
target_include_directories(stereonav_hal_systemd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_hal_systemd PRIVATE stereonav_warnings)
