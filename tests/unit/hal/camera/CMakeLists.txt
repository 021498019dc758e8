# make_camera's URI dispatch.
stereonav_unit_test(test_make_camera SOURCES test_make_camera.cpp LIBS stereonav_camera)
