# libgpiod (1.6, the character-device API) backend of hal::DigitalInput / DigitalOutput.
pkg_check_modules(LIBGPIOD REQUIRED IMPORTED_TARGET libgpiod)
add_library(stereonav_hal_gpiod STATIC gpiod_lines.cpp)
add_library(stereonav::hal_gpiod ALIAS stereonav_hal_gpiod)
target_include_directories(stereonav_hal_gpiod PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_hal_gpiod PUBLIC stereonav_hal PRIVATE PkgConfig::LIBGPIOD stereonav_warnings)
