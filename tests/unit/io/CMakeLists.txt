# Tests for app/io: the PCD reader/writer and the LZF codec under it.
stereonav_unit_test(test_pcd SOURCES test_pcd.cpp LIBS stereonav_io)
stereonav_unit_test(test_lzf SOURCES test_lzf.cpp LIBS stereonav_io)
