# Motor controller drivers on a hal::CanBus: ODrive CAN Simple and CANopen CiA 402 (codecs and
# WheelDrive implementations). Links the hal interfaces only, so it works on any CanBus backend.
add_library(stereonav_hal_motor STATIC
  odrive_protocol.cpp
  canopen_protocol.cpp
  odrive_drive.cpp
  canopen_drive.cpp
)
add_library(stereonav::hal_motor ALIAS stereonav_hal_motor)
target_include_directories(stereonav_hal_motor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_hal_motor PUBLIC stereonav_hal PRIVATE stereonav_warnings)
