# hal/: interfaces to the platform (include/stereonav/hal/: clock, camera, can_bus, gpio,
# wheel_drive, the allocation guard) and their backends, one folder and one library each. hal/
# includes nothing of algo/, app/, cuda/ or board/ (the ctest hal_includes_nothing_above_it).
add_library(stereonav_hal STATIC
  clock/steady_clock.cpp
  image/image_buffer.cpp
  camera/uri_query.cpp  # the ?key=value query of every camera URI: here, below the backends that parse it
)
add_library(stereonav::hal ALIAS stereonav_hal)
target_include_directories(stereonav_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_hal PRIVATE stereonav_warnings)

# The allocation guard replaces the malloc family, so it must be linked into each executable as
# objects (a static archive member could be dropped by the linker).
add_library(stereonav_alloc_guard OBJECT alloc_guard/alloc_guard.cpp)
target_include_directories(stereonav_alloc_guard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_alloc_guard PRIVATE stereonav_warnings)

# Backends, each in its own folder with its own CMakeLists.txt and library:
#   fake/ (CAN bus, GPIO for tests and the simulator), socketcan/, gpiod/, motor/ (ODrive, CANopen
#   drivers on a CanBus), replay/, aravis/, uvc/, camera/ (make_camera: the URI -> backend factory), systemd/ (sd_notify).
find_package(PkgConfig REQUIRED)
foreach(_backend fake socketcan gpiod motor replay aravis uvc camera systemd)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_backend}/CMakeLists.txt)
    add_subdirectory(${_backend})
  endif()
endforeach()
