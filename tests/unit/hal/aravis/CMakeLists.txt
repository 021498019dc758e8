# The GigE backend against Aravis's fake GigE Vision camera over loopback (in-process, and the
# arv-fake-gv-camera-0.8 process with packet loss). Only where the backend is built.
if(TARGET stereonav_hal_aravis)
  stereonav_unit_test(test_aravis_camera SOURCES test_aravis_camera.cpp LIBS stereonav_hal_aravis PkgConfig::ARAVIS)
endif()
