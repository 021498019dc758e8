# hal/systemd: the sd_notify datagram (READY=1, WATCHDOG=1). Compiled from its source here, so the
# test builds whether or not hal/CMakeLists.txt lists the backend yet.
stereonav_unit_test(test_sd_notify SOURCES test_sd_notify.cpp ${PROJECT_SOURCE_DIR}/hal/systemd/sd_notify.cpp)
target_include_directories(test_sd_notify PRIVATE ${PROJECT_SOURCE_DIR}/hal/systemd/include)
