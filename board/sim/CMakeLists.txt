file(GLOB _sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(stereonav_sim STATIC ${_sim_sources})
add_library(stereonav::sim ALIAS stereonav_sim)
target_include_directories(stereonav_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_sim PUBLIC stereonav_algo stereonav_hal PRIVATE stereonav_warnings)

# The bundled scenarios and the board files, compiled in (embedded_files.h). Re-run at configure
# time whenever one of them changes (CMAKE_CONFIGURE_DEPENDS) or a new one appears (the globs).
include(${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake)
file(GLOB _embedded CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.yaml
     ${PROJECT_SOURCE_DIR}/board/*/board.yaml)
embed_files(OUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp ROOT ${PROJECT_SOURCE_DIR} FILES ${_embedded})
target_sources(stereonav_sim PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp)
