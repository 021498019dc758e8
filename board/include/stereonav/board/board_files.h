// The board files (board/<name>/board.yaml: each board's wiring as data), compiled into the binary
// so the product runs without its source tree. Generated at configure time by board/CMakeLists.txt
// (embed_files.cmake); parsing them is the run job's (app/run/config.h).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "stereonav/board/embedded_file.h"

namespace stereonav::board {

// Every board file, sorted by path; `count` receives how many.
const EmbeddedFile* embedded_board_files(std::size_t* count);

// The text of board/<name>/board.yaml; nullptr when no board of that name is compiled in.
const char* board_file(const std::string& name);
// The names of the compiled-in boards, sorted.
std::vector<std::string> board_names();

}  // namespace stereonav::board
