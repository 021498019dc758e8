# The userspace fakes: an in-process CAN network and digital lines, for tests and the simulator.
add_library(stereonav_hal_fake STATIC fake_can_bus.cpp fake_gpio.cpp)
add_library(stereonav::hal_fake ALIAS stereonav_hal_fake)
target_include_directories(stereonav_hal_fake PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_hal_fake PUBLIC stereonav_hal PRIVATE stereonav_warnings)
