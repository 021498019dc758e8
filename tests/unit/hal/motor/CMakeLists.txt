# The motor drivers: codecs against documented byte vectors, the WheelDrive contract of each
# driver on the fake bus, random frames on every id, and OdriveDrive against SimOdrive.
stereonav_unit_test(test_odrive_protocol SOURCES test_odrive_protocol.cpp LIBS stereonav_hal_motor)
stereonav_unit_test(test_canopen_protocol SOURCES test_canopen_protocol.cpp LIBS stereonav_hal_motor)
stereonav_unit_test(test_odrive_drive SOURCES test_odrive_drive.cpp LIBS stereonav_hal_motor stereonav_hal_fake)
stereonav_unit_test(test_canopen_drive SOURCES test_canopen_drive.cpp LIBS stereonav_hal_motor stereonav_hal_fake)
stereonav_unit_test(test_drive_random_frames SOURCES test_drive_random_frames.cpp
                    LIBS stereonav_hal_motor stereonav_hal_fake)
stereonav_unit_test(test_odrive_sim_closed_loop SOURCES test_odrive_sim_closed_loop.cpp
                    LIBS stereonav_hal_motor stereonav_hal_fake stereonav_sim)
stereonav_unit_test(test_drive_stop_contract SOURCES test_drive_stop_contract.cpp
                    LIBS stereonav_hal_motor stereonav_hal_fake)
