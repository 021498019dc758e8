// Files compiled into the binary so the product runs without its source tree: the bundled
// scenarios (board/sim/scenarios/*.yaml). Generated at configure time by board/sim/CMakeLists.txt
// (board/embed_files.cmake). The board files are the board target's (stereonav/board/board_files.h).
#pragma once

#include <cstddef>

#include "stereonav/board/embedded_file.h"

namespace stereonav::sim {

using board::EmbeddedFile;  // path e.g. "board/sim/scenarios/default.yaml"

// Every bundled scenario file, sorted by path; `count` receives how many.
const EmbeddedFile* embedded_files(std::size_t* count);

}  // namespace stereonav::sim
