file(GLOB _sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(stereonav_sim STATIC ${_sim_sources})
add_library(stereonav::sim ALIAS stereonav_sim)
target_include_directories(stereonav_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The rig (sim_rig.h) holds the fake CAN network and e-stop line, and reads a hal::WheelDrive's
# feedback on a real bus (hal/motor's header only); stereonav_boards gives board::EmbeddedFile.
target_link_libraries(stereonav_sim PUBLIC stereonav_algo stereonav_hal stereonav_hal_fake stereonav_boards
                      PRIVATE stereonav_hal_motor stereonav_warnings)

# The bundled scenarios, compiled in (embedded_files.h; the board files are the board target's).
# Re-run at configure time whenever one of them changes or a new one appears (the glob).
file(GLOB _scenarios CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.yaml)
embed_files(OUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp ROOT ${PROJECT_SOURCE_DIR}
            HEADER stereonav/sim/embedded_files.h NAMESPACE stereonav::sim FUNCTION embedded_files
            FILES ${_scenarios})
target_sources(stereonav_sim PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp)
