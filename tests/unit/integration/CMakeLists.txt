# Tests that cross the HAL and the stereo front end: a GigE camera (Aravis's in-process fake GigE
# Vision camera on loopback) through hal::make_camera into the StereoPipeline's cloud. Only where
# the GigE backend is built.
if(TARGET stereonav_hal_aravis)
  stereonav_unit_test(test_gige_to_cloud SOURCES test_gige_to_cloud.cpp
                      LIBS stereonav_camera stereonav_stereo stereonav_sim PkgConfig::ARAVIS)
endif()
