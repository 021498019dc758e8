# uvc:<vid:pid[:serial]>: side-by-side stereo USB Video Class cameras through libuvc on libusb-1.0
# (Debian: libuvc-dev, libusb-1.0-0-dev). Skipped, with a message, where libuvc is not installed:
# make_camera then refuses uvc: URIs. The payload assembler, URI parser, YUYV split and frame ring
# need no libuvc, but live here with the backend that uses them.
pkg_check_modules(LIBUVC IMPORTED_TARGET libuvc)
pkg_check_modules(LIBUSB IMPORTED_TARGET libusb-1.0)
if(NOT LIBUVC_FOUND OR NOT LIBUSB_FOUND)
  message(STATUS "libuvc or libusb-1.0 not found: the uvc: camera backend is not built (apt-get install libuvc-dev libusb-1.0-0-dev)")
  return()
endif()
add_library(stereonav_hal_uvc STATIC uvc_camera.cpp uvc_stereo_camera.cpp uvc_frame_ring.cpp uvc_payload_assembler.cpp
            uvc_spec.cpp)
add_library(stereonav::hal_uvc ALIAS stereonav_hal_uvc)
target_include_directories(stereonav_hal_uvc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stereonav_hal_uvc PUBLIC stereonav_hal PRIVATE PkgConfig::LIBUVC PkgConfig::LIBUSB stereonav_warnings)
# MJPEG (format=mjpeg) through libjpeg-turbo (Debian: libturbojpeg0-dev); without it open() refuses
# format=mjpeg and says why.
pkg_check_modules(TURBOJPEG IMPORTED_TARGET GLOBAL libturbojpeg)
if(TURBOJPEG_FOUND)
  target_sources(stereonav_hal_uvc PRIVATE mjpeg_decoder.cpp)
  target_link_libraries(stereonav_hal_uvc PRIVATE PkgConfig::TURBOJPEG)
  target_compile_definitions(stereonav_hal_uvc PUBLIC STEREONAV_HAVE_TURBOJPEG=1)
else()
  message(STATUS "libturbojpeg not found: uvc: cameras refuse format=mjpeg (apt-get install libturbojpeg0-dev)")
endif()
find_package(Threads REQUIRED)
target_link_libraries(stereonav_hal_uvc PUBLIC Threads::Threads)
