// The compiled-in files: every board file is the board target's (board_file / board_names), the
// sim library's embedded files are its bundled scenarios only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "stereonav/board/board_files.h"
#include "stereonav/sim/embedded_files.h"

namespace stereonav {
namespace {

TEST(BoardFiles, EveryBoardIsCompiledInByName) {
  const std::vector<std::string> names = board::board_names();
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  EXPECT_NE(std::find(names.begin(), names.end(), "sim"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "jetson-orin-nano"), names.end());
  for (const std::string& n : names) {
    const char* text = board::board_file(n);
    ASSERT_NE(text, nullptr) << n;
    EXPECT_NE(std::strstr(text, ("name: " + n).c_str()), nullptr) << n;
  }
  EXPECT_EQ(board::board_file("nope"), nullptr);
  EXPECT_EQ(board::board_file("sim/scenarios/default"), nullptr);
}

TEST(SimEmbeddedFiles, AreTheBundledScenariosOnly) {
  std::size_t n = 0;
  const sim::EmbeddedFile* files = sim::embedded_files(&n);
  ASSERT_GT(n, 0u);
  bool has_default = false;
  for (std::size_t k = 0; k < n; ++k) {
    const std::string p = files[k].path;
    EXPECT_EQ(p.rfind("board/sim/scenarios/", 0), 0u) << p;
    has_default = has_default || p == "board/sim/scenarios/default.yaml";
  }
  EXPECT_TRUE(has_default);
}

}  // namespace
}  // namespace stereonav
