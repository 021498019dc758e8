// A text file compiled into the binary by board/embed_files.cmake: the board files
// (board_files.h) and the simulator's scenarios (stereonav/sim/embedded_files.h).
#pragma once

namespace stereonav::board {

struct EmbeddedFile {
  const char* path;  // repository path, e.g. "board/sim/board.yaml"
  const char* text;
};

}  // namespace stereonav::board
