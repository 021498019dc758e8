# make_camera (camera.h): the URI -> backend factory. replay: always; gige: and uvc: when their
# backends were built (hal/CMakeLists.txt adds aravis/ and uvc/ before this folder).
add_library(stereonav_camera STATIC make_camera.cpp)
add_library(stereonav::camera ALIAS stereonav_camera)
target_link_libraries(stereonav_camera PUBLIC stereonav_hal stereonav_hal_replay PRIVATE stereonav_warnings)
if(TARGET stereonav_hal_aravis)
  target_link_libraries(stereonav_camera PUBLIC stereonav_hal_aravis)
  target_compile_definitions(stereonav_camera PRIVATE STEREONAV_HAVE_ARAVIS)
endif()
if(TARGET stereonav_hal_uvc)
  target_link_libraries(stereonav_camera PUBLIC stereonav_hal_uvc)
  target_compile_definitions(stereonav_camera PRIVATE STEREONAV_HAVE_UVC)
endif()
