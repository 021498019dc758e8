# hal/: interfaces to the platform (clock, allocation guard; camera, CAN, GPIO in later issues) and
# their backends. hal/ never includes algo/.
add_library(stereonav_hal STATIC
  clock/steady_clock.cpp
)
add_library(stereonav::hal ALIAS stereonav_hal)
target_include_directories(stereonav_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_hal PRIVATE stereonav_warnings)

# The allocation guard replaces the malloc family, so it must be linked into each executable as
# objects (a static archive member could be dropped by the linker).
add_library(stereonav_alloc_guard OBJECT alloc_guard/alloc_guard.cpp)
target_include_directories(stereonav_alloc_guard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_alloc_guard PRIVATE stereonav_warnings)
