// libFuzzer entry point: arbitrary bytes as the text of a run config (--config), a board file
// (board/<name>/board.yaml) and a scenario file, through the loaders `stereonav run` and `replay`
// use on such texts: yaml::parse, then parse_run_config, parse_board and parse_scenario. Each must
// return or throw YamlError / ConfigFileError (what cmd_run reports and compose_replay converts);
// any other exception (it reaches std::terminate), a crash or a sanitizer report is a bug.
// Run: ./config_files_fuzz -max_len=65536 corpus/ (seeds: the board files, scenarios, run configs).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "run/config.h"
#include "run/scenario_file.h"
#include "run/schema.h"
#include "stereonav/io/yaml_subset.h"

namespace {

// Relative names in the texts (map.load, goal.file, camera.calibration) resolve against a
// directory that does not exist, so no input can reach a file of this machine by a relative name.
constexpr const char* kBaseDir = "/nonexistent/stereonav-fuzz";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace stereonav;
  const std::string text(reinterpret_cast<const char*>(data), size);
  // The same bytes as each kind of file: a seed of one kind exercises its own schema, and the
  // others refuse its keys early.
  try {
    const io::yaml::Node root = io::yaml::parse(std::string_view(text), "fuzz.yaml");
    try {
      const app::RunConfig r = app::parse_run_config(root, kBaseDir);
      if (r.stereo_sgm_paths != 4 && r.stereo_sgm_paths != 5 && r.stereo_sgm_paths != 8) std::abort();
    } catch (const app::ConfigFileError&) {
    }
    try {
      const app::BoardConfig b = app::parse_board(root, kBaseDir);
      if (b.name.empty() || b.node_id_left == b.node_id_right) std::abort();
    } catch (const app::ConfigFileError&) {
    }
  } catch (const io::yaml::YamlError&) {
  }
  try {
    const sim::Scenario sc = app::parse_scenario(text, "fuzz.yaml");
    if (sc.name.empty()) std::abort();
  } catch (const app::ConfigFileError&) {
  } catch (const io::yaml::YamlError&) {
  }
  return 0;
}
