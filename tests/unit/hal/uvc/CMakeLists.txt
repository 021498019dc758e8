# The uvc: backend without a device: payload assembly on synthetic payload streams, the frame
# ring, the URI parser and YUYV split, and open() failing cleanly when no camera is attached.
if(TARGET stereonav_hal_uvc)
  foreach(_name test_uvc_payload_assembler test_uvc_camera test_uvc_stereo_camera)
    stereonav_unit_test(${_name} SOURCES ${_name}.cpp LIBS stereonav_hal_uvc)
    target_include_directories(${_name} PRIVATE ${PROJECT_SOURCE_DIR}/hal/uvc)
  endforeach()
  # MJPEG: real JPEGs from libjpeg-turbo's encoder (the build has the decoder only with it).
  if(TARGET PkgConfig::TURBOJPEG)
    stereonav_unit_test(test_uvc_mjpeg SOURCES test_uvc_mjpeg.cpp LIBS stereonav_hal_uvc PkgConfig::TURBOJPEG)
    target_include_directories(test_uvc_mjpeg PRIVATE ${PROJECT_SOURCE_DIR}/hal/uvc)
  endif()
endif()
