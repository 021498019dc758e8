# The uvc: backend without a device: payload assembly on synthetic payload streams, the frame
# ring, the URI parser and YUYV split, and open() failing cleanly when no camera is attached.
if(TARGET stereonav_hal_uvc)
  foreach(_name test_uvc_payload_assembler test_uvc_camera test_uvc_stereo_camera)
    stereonav_unit_test(${_name} SOURCES ${_name}.cpp LIBS stereonav_hal_uvc)
    target_include_directories(${_name} PRIVATE ${PROJECT_SOURCE_DIR}/hal/uvc)
  endforeach()
endif()
