# make_camera's URI dispatch; the query parser every camera scheme shares (in stereonav_hal).
stereonav_unit_test(test_make_camera SOURCES test_make_camera.cpp LIBS stereonav_camera)
stereonav_unit_test(test_uri_query SOURCES test_uri_query.cpp)
