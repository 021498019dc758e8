// stereonav: the onboard obstacle-avoidance and navigation module. Subcommand dispatch.
#include <cstdio>
#include <cstring>
#include <exception>

#include "cli_args.h"
#include "commands.h"

namespace {

constexpr const char* kUsage =
    "usage: stereonav <command> [options]\n"
    "commands:\n"
    "  process  run the point-cloud core (filter, voxel grid, RANSAC floor, obstacles) on a PCD file\n"
    "  synth    write a synthetic stereo-camera room cloud as a PCD file\n"
    "  synth-map write a synthetic building floor plan as a ROS map (YAML + PGM)\n"
    "  plan     plan a path on a recorded ROS map (costmap, global path, waypoints, local planner)\n"
    "Run 'stereonav <command> --help' for a command's options.\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  try {
    if (std::strcmp(argv[1], "process") == 0) return stereonav::app::cmd_process(argc, argv);
    if (std::strcmp(argv[1], "synth") == 0) return stereonav::app::cmd_synth(argc, argv);
    if (std::strcmp(argv[1], "synth-map") == 0) return stereonav::app::cmd_synth_map(argc, argv);
    if (std::strcmp(argv[1], "plan") == 0) return stereonav::app::cmd_plan(argc, argv);
  } catch (const stereonav::app::UsageError& e) {
    std::fprintf(stderr, "stereonav %s: %s\nRun 'stereonav %s --help' for its options.\n", argv[1], e.what(),
                 argv[1]);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stereonav %s: %s\n", argv[1], e.what());
    return 1;
  }
  std::fprintf(stderr, "stereonav: unknown command '%s'\n%s", argv[1], kUsage);
  return 2;
}
