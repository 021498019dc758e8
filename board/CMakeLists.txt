# board/: one folder per board, its wiring as data (board/<name>/board.yaml), and the board target
# that compiles those files in (stereonav_boards, board_files.h). sim/ is the simulator: its rig
# (physics, events, pacing), the synthetic-world generators and the bundled scenarios. The
# composition roots that turn a board into the run job's ports live in app/run/ (compose_*.cpp).
include(${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake)

add_library(stereonav_boards STATIC board_files.cpp)
add_library(stereonav::boards ALIAS stereonav_boards)
target_include_directories(stereonav_boards PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_boards PRIVATE stereonav_warnings)
# Every board file, compiled in (re-run at configure time when one changes or a new one appears).
file(GLOB _boards CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/board.yaml)
embed_files(OUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_boards.cpp ROOT ${PROJECT_SOURCE_DIR}
            HEADER stereonav/board/board_files.h NAMESPACE stereonav::board FUNCTION embedded_board_files
            FILES ${_boards})
target_sources(stereonav_boards PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/embedded_boards.cpp)

add_subdirectory(sim)
