// `stereonav synth-map`: writes a synthetic building floor plan (board/sim) as a ROS map_server
// map, so planning can be tried and benchmarked on maps far larger than a recorded one.
#include <cstdio>
#include <string>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "stereonav/io/ros_map.h"
#include "stereonav/sim/synthetic_floorplan.h"

namespace stereonav::app {
namespace {

constexpr const char* kHelp =
    "usage: stereonav synth-map --out FILE.yaml [--width CELLS] [--height CELLS] [--resolution M]\n"
    "         [--room M] [--door M] [--seed N]\n"
    "  Draws rooms on a grid (8 m pitch, 0.15 m walls, one 1.2 m door per wall), shelf rows and\n"
    "  boxes, unknown outside the walls; writes FILE.yaml and FILE.pgm (1000x1700 at 0.05 m default).\n";

}  // namespace

int cmd_synth_map(int argc, char** argv) {
  const CliArgs args(argc, argv, 2,
                     {{"help", false}, {"out", true}, {"width", true}, {"height", true}, {"resolution", true},
                      {"room", true}, {"door", true}, {"seed", true}});
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const auto out = args.str("out");
  if (!out) throw UsageError("--out FILE.yaml is required");
  sim::FloorplanConfig c;
  c.width = static_cast<int>(args.integer_or("width", c.width, 50, io::kRosMapMaxSide));
  c.height = static_cast<int>(args.integer_or("height", c.height, 50, io::kRosMapMaxSide));
  c.resolution_m = static_cast<float>(args.number_or("resolution", c.resolution_m, 0.01, 1.0));
  c.room_m = static_cast<float>(args.number_or("room", c.room_m, 4.0, 100.0));
  c.door_m = static_cast<float>(args.number_or("door", c.door_m, 0.5, 3.0));
  c.seed = static_cast<std::uint32_t>(args.integer_or("seed", c.seed, 0, 0xFFFFFFFFll));
  map::StateGrid grid;
  sim::render_floorplan(c, &grid);
  io::save_ros_map(*out, grid);
  std::printf("wrote %s: %dx%d cells at %.3f m\n", out->c_str(), c.width, c.height,
              static_cast<double>(c.resolution_m));
  return 0;
}

}  // namespace stereonav::app

STEREONAV_COMMAND("synth-map", "write a synthetic building floor plan as a ROS map (YAML + PGM)", stereonav::app::cmd_synth_map)
