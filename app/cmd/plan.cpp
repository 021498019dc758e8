// `stereonav plan`: the recorded map's costmap, the global path with waypoints and one local
// planner cycle from the start, with timings measured inside the process; optionally a picture.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "out/json_writer.h"
#include "out/plan_picture.h"
#include "stereonav/algo/plan/costmap.h"
#include "stereonav/algo/plan/global_planner.h"
#include "stereonav/algo/plan/teb_planner.h"
#include "stereonav/algo/plan/waypoints.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/clock.h"
#include "stereonav/io/ros_map.h"

namespace stereonav::app {
namespace {

constexpr const char* kHelp =
    "usage: stereonav plan --map FILE.yaml --start X,Y[,YAW] --goal X,Y [--robot-radius M]\n"
    "         [--min-width M] [--drift-margin M] [--inflation M] [--cost-weight W] [--allow-unknown]\n"
    "         [--no-smooth] [--repeat N] [--json] [--png OUT.png] [--png-scale N]\n"
    "  Coordinates are metres in the map frame (as the map's origin defines); YAW in radians.\n"
    "  --robot-radius M (0.30)  the robot's circumscribed radius\n"
    "  --min-width M (0.70)     passages narrower than this are closed\n"
    "  --drift-margin M (0.05)  extra clearance for odometry drift: lethal radius =\n"
    "                           max(robot radius + drift margin, min width / 2)\n"
    "  --inflation M (0.50)     decaying cost beyond the lethal radius keeps clearance\n"
    "  --cost-weight W (0.25)   how much that cost lengthens a move (0: shortest path)\n"
    "  --allow-unknown          plan through unknown cells\n"
    "  --repeat N (1)           run N times; timings are medians\n"
    "  --png OUT.png            draw the map, inflation, path and waypoints\n"
    "Exit status: 0 when a path was produced (reachable or not), 1 when the start is refused or a\n"
    "file cannot be read, 2 for a usage error.\n";

std::vector<double> parse_list(const std::string& opt, const std::string& text, std::size_t min_n,
                               std::size_t max_n) {
  std::vector<double> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = text.find(',', pos);
    const std::string part = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || !std::isfinite(v)) {
      throw UsageError("--" + opt + " wants numbers separated by commas, got '" + text + "'");
    }
    out.push_back(v);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (out.size() < min_n || out.size() > max_n) {
    throw UsageError("--" + opt + " wants " + (min_n == max_n ? std::to_string(min_n) : std::to_string(min_n) + " or " +
                                                                                            std::to_string(max_n)) +
                     " numbers, got '" + text + "'");
  }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int cmd_plan(int argc, char** argv) {
  const std::vector<OptionSpec> specs = {
      {"help", false},          {"map", true},        {"start", true},       {"goal", true},
      {"robot-radius", true},   {"min-width", true},  {"drift-margin", true}, {"inflation", true},
      {"cost-weight", true},    {"allow-unknown", false}, {"no-smooth", false}, {"repeat", true},
      {"json", false},          {"png", true},        {"png-scale", true},
  };
  CliArgs args(argc, argv, 2, specs);
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const auto map_path = args.str("map");
  if (!map_path) throw UsageError("--map FILE.yaml is required");
  if (!args.has("start")) throw UsageError("--start X,Y[,YAW] is required");
  if (!args.has("goal")) throw UsageError("--goal X,Y is required");
  const std::vector<double> start = parse_list("start", *args.str("start"), 2, 3);
  const std::vector<double> goal = parse_list("goal", *args.str("goal"), 2, 2);

  plan::InflationConfig inflation;
  inflation.robot_radius_m = static_cast<float>(args.number_or("robot-radius", inflation.robot_radius_m, 0.0, 10.0));
  inflation.min_passage_width_m =
      static_cast<float>(args.number_or("min-width", inflation.min_passage_width_m, 0.0, 20.0));
  inflation.drift_margin_m = static_cast<float>(args.number_or("drift-margin", inflation.drift_margin_m, 0.0, 10.0));
  inflation.inflation_m = static_cast<float>(args.number_or("inflation", inflation.inflation_m, 0.0, 20.0));
  inflation.allow_unknown = args.has("allow-unknown");
  plan::GlobalPlannerConfig global;
  global.cost_weight = static_cast<float>(args.number_or("cost-weight", global.cost_weight, 0.0, 20.0));
  global.smooth = !args.has("no-smooth");
  const std::size_t repeat = static_cast<std::size_t>(args.integer_or("repeat", 1, 1, 100000));
  const bool json = args.has("json");
  const int png_scale = static_cast<int>(args.integer_or("png-scale", 0, 0, 16));

  // Init: load the recorded map and size everything (allocations allowed here only).
  map::StateGrid states;
  io::load_ros_map(*map_path, &states);
  const map::GridGeometry& geo = states.geometry();
  plan::Costmap costmap(geo.width, geo.height);
  plan::GlobalPlanner planner(geo.width, geo.height, global);
  plan::WaypointTracker tracker(plan::WaypointConfig{}, geo.cell_count() + 16);
  plan::TebConfig teb_config;
  teb_config.robot_radius_m = inflation.robot_radius_m;
  plan::TebPlanner teb(teb_config);
  if (teb.config_error() != nullptr) {
    throw UsageError(std::string("the local planner refuses --robot-radius (") + teb.config_error() + ")");
  }
  std::vector<Eigen::Vector2f> local_path(teb_config.path_capacity);  // the TEB keeps no more than this

  hal::SteadyClock clock;
  std::vector<double> inflate_ms, global_ms, local_ms;
  plan::PlanResult result;
  plan::TebOutput local;
  Status status = Status::kOk;
  std::uint64_t allocations_after_first = 0;
  const plan::Point2 start_p{static_cast<float>(start[0]), static_cast<float>(start[1])};
  const plan::Point2 goal_p{static_cast<float>(goal[0]), static_cast<float>(goal[1])};
  for (std::size_t r = 0; r < repeat; ++r) {
    hal::alloc_guard::Scope guard;
    const std::int64_t t0 = clock.now_ns();
    if (costmap.build(states, inflation) != Status::kOk) {
      throw std::runtime_error("the costmap refused the map or the inflation settings");
    }
    const std::int64_t t1 = clock.now_ns();
    status = planner.plan(costmap, start_p, goal_p, &result);
    const std::int64_t t2 = clock.now_ns();
    std::int64_t local_ns = 0;
    if (result.has_path) {
      if (tracker.set_path(planner.path(), result.reachable) != Status::kOk) {
        throw std::runtime_error("the path did not fit the waypoint tracker");  // sized for every cell
      }
      // The local planner follows the resampled path from the start.
      std::size_t n = 0;
      for (std::size_t k = 0; k < tracker.size() && n < local_path.size(); ++k) {
        local_path[n++] = {tracker[k].x_m, tracker[k].y_m};
      }
      plan::TebInput in;
      const float yaw = start.size() == 3 ? static_cast<float>(start[2])
                                          : std::atan2(local_path[0].y() - start_p.y_m, local_path[0].x() - start_p.x_m);
      in.pose = {start_p.x_m, start_p.y_m, yaw};
      in.path = local_path.data();
      in.path_size = n;
      in.path_ends_at_goal = n == tracker.size();  // the goal, or the closest point: a stop either way
      const std::int64_t t_local = clock.now_ns();
      teb.reset();
      local = teb.step(in, costmap.clearance_m());
      local_ns = clock.now_ns() - t_local;
    }
    if (r > 0) allocations_after_first += guard.allocations();
    inflate_ms.push_back(static_cast<double>(t1 - t0) * 1e-6);
    global_ms.push_back(static_cast<double>(t2 - t1) * 1e-6);
    local_ms.push_back(static_cast<double>(local_ns) * 1e-6);
  }
  if (status == Status::kCapacityExceeded) throw std::runtime_error("the path did not fit its buffer");

  if (const auto png = args.str("png")) {
    write_plan_picture(*png, states, costmap, planner.path(), start_p, goal_p, result, png_scale);
  }

  const char* outcome = plan::to_string(result.outcome);
  if (!json) {
    if (!result.has_path) {
      std::fprintf(stderr, "stereonav plan: no path: %s\n", outcome);
      return 1;
    }
    std::printf("%s: %dx%d cells at %.3f m; lethal radius %.3f m\n", map_path->c_str(), geo.width, geo.height,
                static_cast<double>(geo.resolution_m), static_cast<double>(costmap.lethal_radius_m()));
    std::printf("%s: %zu waypoints, %.3f m (cell path %.3f m), min clearance %.3f m, end (%.3f, %.3f)\n",
                result.reachable ? "goal reached" : "goal UNREACHABLE, planned to the closest reachable point",
                planner.path().size(), static_cast<double>(result.path_length_m),
                static_cast<double>(result.cell_path_length_m), static_cast<double>(result.min_clearance_m),
                static_cast<double>(result.end.x_m), static_cast<double>(result.end.y_m));
    std::printf("local: v %.3f m/s, omega %.3f rad/s (%s)\n", static_cast<double>(local.command.v_mps),
                static_cast<double>(local.command.omega_radps), plan::to_string(local.stop));
    std::printf("median ms over %zu: inflate %.3f, global %.3f, local %.3f\n", repeat, median(inflate_ms),
                median(global_ms), median(local_ms));
    return 0;
  }

  JsonWriter w;
  w.begin_object();
  w.value("reachable", result.reachable);
  if (result.has_path) {
    w.begin_array("goal_reached_point");
    w.value(nullptr, static_cast<double>(result.end.x_m));
    w.value(nullptr, static_cast<double>(result.end.y_m));
    w.end_array();
  } else {
    w.null("goal_reached_point");
  }
  w.value("path_length_m", static_cast<double>(result.path_length_m));
  w.begin_array("waypoints");
  for (const plan::Point2& p : planner.path()) {
    w.begin_array();
    w.value(nullptr, static_cast<double>(p.x_m));
    w.value(nullptr, static_cast<double>(p.y_m));
    w.end_array();
  }
  w.end_array();
  w.value("min_clearance_m", static_cast<double>(result.min_clearance_m));
  w.begin_object("timings_ms");
  w.value("inflate", median(inflate_ms));
  w.value("global", median(global_ms));
  w.value("local", median(local_ms));
  w.end_object();
  w.value("outcome", outcome);
  w.value("escaped_start", result.escaped_start);
  w.value("cell_path_length_m", static_cast<double>(result.cell_path_length_m));
  w.value("expanded_cells", static_cast<std::uint64_t>(result.expanded));
  w.value("lethal_radius_m", static_cast<double>(costmap.lethal_radius_m()));
  w.begin_object("local");
  w.value("v_mps", static_cast<double>(local.command.v_mps));
  w.value("omega_radps", static_cast<double>(local.command.omega_radps));
  w.value("stop", plan::to_string(local.stop));
  w.value("band_poses", static_cast<std::uint64_t>(local.diagnostics.band_size));
  w.end_object();
  w.begin_object("map");
  w.value("width", static_cast<std::int64_t>(geo.width));
  w.value("height", static_cast<std::int64_t>(geo.height));
  w.value("resolution_m", static_cast<double>(geo.resolution_m));
  w.end_object();
  // Runs after the first are counted: with --repeat 1 nothing was measured (null, not 0).
  if (repeat > 1) {
    w.value("heap_allocations", allocations_after_first);
  } else {
    w.null("heap_allocations");
  }
  w.value("repeat", static_cast<std::uint64_t>(repeat));
  w.end_object();
  std::printf("%s\n", w.str().c_str());
  return result.has_path ? 0 : 1;
}

}  // namespace stereonav::app

STEREONAV_COMMAND("plan", "plan a path on a recorded ROS map (costmap, global path, waypoints, local planner)", stereonav::app::cmd_plan)
