# tests for board/sim
stereonav_unit_test(test_synthetic_room SOURCES test_synthetic_room.cpp LIBS stereonav_sim)
