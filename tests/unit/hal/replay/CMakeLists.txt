# The replay camera and its PNG decoder, on PNG files the tests write.
find_package(ZLIB REQUIRED)
stereonav_unit_test(test_replay_png_decoder SOURCES test_png_decoder.cpp LIBS stereonav_hal_replay ZLIB::ZLIB)
target_include_directories(test_replay_png_decoder PRIVATE ${PROJECT_SOURCE_DIR}/hal/replay)
stereonav_unit_test(test_replay_camera SOURCES test_replay_camera.cpp LIBS stereonav_hal_replay ZLIB::ZLIB)
