// Files compiled into the binary so the product runs without its source tree: the bundled
// scenarios (board/sim/scenarios/*.yaml) and every board file (board/*/board.yaml). Generated at
// configure time by board/sim/CMakeLists.txt (embed_files.cmake).
#pragma once

#include <cstddef>

namespace stereonav::sim {

struct EmbeddedFile {
  const char* path;  // repository path, e.g. "board/sim/scenarios/default.yaml"
  const char* text;
};

// Every embedded file, sorted by path; `count` receives how many.
const EmbeddedFile* embedded_files(std::size_t* count);

}  // namespace stereonav::sim
