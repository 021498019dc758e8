# gige:<name-or-address>: GigE Vision cameras through Aravis 0.8 (Debian: libaravis-dev). Skipped,
# with a message, where Aravis is not installed: make_camera then refuses gige: URIs.
pkg_check_modules(ARAVIS IMPORTED_TARGET GLOBAL aravis-0.8)
if(NOT ARAVIS_FOUND)
  message(STATUS "aravis-0.8 not found: the gige: camera backend is not built (apt-get install libaravis-dev)")
  return()
endif()
add_library(stereonav_hal_aravis STATIC aravis_camera.cpp)
target_include_directories(stereonav_hal_aravis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_hal_aravis PUBLIC stereonav_hal PRIVATE PkgConfig::ARAVIS stereonav_warnings)
