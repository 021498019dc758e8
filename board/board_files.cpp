// Lookups over the compiled-in board files (board_files.h).
#include "stereonav/board/board_files.h"

#include <algorithm>

namespace stereonav::board {

const char* board_file(const std::string& name) {
  const std::string path = "board/" + name + "/board.yaml";
  std::size_t n = 0;
  const EmbeddedFile* files = embedded_board_files(&n);
  for (std::size_t k = 0; k < n; ++k) {
    if (path == files[k].path) return files[k].text;
  }
  return nullptr;
}

std::vector<std::string> board_names() {
  const std::string prefix = "board/", suffix = "/board.yaml";
  std::vector<std::string> out;
  std::size_t n = 0;
  const EmbeddedFile* files = embedded_board_files(&n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::string p = files[k].path;
    out.push_back(p.substr(prefix.size(), p.size() - prefix.size() - suffix.size()));
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace stereonav::board
