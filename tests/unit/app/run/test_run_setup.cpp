// Setup of a run in-process: parse_board / parse_run_config put each value where the stage configs
// (setup.h) take it from, a bad value is refused naming its key, and the stage configs carry the
// board's or the config's numbers (the config's limits over the board's).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "run/config.h"
#include "run/perception.h"
#include "run/setup.h"
#include "stereonav/io/yaml_subset.h"
#include "thrown.h"

namespace stereonav::app::test {
namespace {

RunConfig run_config(const std::string& text) { return parse_run_config(io::yaml::parse(text, "run.yaml"), ""); }
BoardConfig board(const std::string& text) { return parse_board(io::yaml::parse(text, "board.yaml"), ""); }

// The message of the ConfigFileError that `f` throws ("" when it throws none).
template <class F>
std::string refusal(F f) {
  return stereonav::test::thrown_message<ConfigFileError>(f);
}

TEST(RunSetup, RunConfigValuesLandInTheStageConfigs) {
  const RunConfig cfg = run_config(
      "control:\n  rate_hz: 20\n  acc_lin_mps2: 0.8\n  acc_ang_radps2: 2.5\ncamera:\n  max_frame_age_ms: 300\n"
      "  resume_frames: 5\nplanner:\n  inflation_m: 0.25\n  allow_unknown: false\nmap:\n  resolution_m: 0.05\n"
      "  size_m: [12, 8]\n  origin_m: [-6, -4]\ncompute: cuda\n");
  EXPECT_EQ(cfg.compute, "cuda");
  const BoardConfig b = load_board("sim");
  const MotionLimits lim = motion_limits(b, cfg);
  EXPECT_DOUBLE_EQ(lim.acc_lin_mps2, 0.8);                    // the config's
  EXPECT_DOUBLE_EQ(lim.v_max_mps, b.v_max_mps);               // the board's: the config sets none
  EXPECT_DOUBLE_EQ(lim.omega_max_radps, b.omega_max_radps);
  EXPECT_DOUBLE_EQ(lim.acc_ang_radps2, 2.5);
  EXPECT_EQ(period_ns(cfg), 50000000);

  const control::GateConfig g = gate_config(cfg, lim, 0.05);
  EXPECT_EQ(g.max_frame_age_ms, 300);
  EXPECT_EQ(g.fresh_frames_to_resume, 5);
  EXPECT_DOUBLE_EQ(g.a_max_mps2, 0.8);
  EXPECT_DOUBLE_EQ(g.max_dt_ms, 100.0);  // two periods

  const plan::NavigatorConfig nc = navigator_config(b, cfg, lim, 0.05, 1000);
  EXPECT_FLOAT_EQ(nc.inflation.inflation_m, 0.25f);
  EXPECT_FALSE(nc.inflation.allow_unknown);
  EXPECT_FLOAT_EQ(nc.teb.acc_lin_mps2, 0.8f);
  EXPECT_FLOAT_EQ(nc.teb.control_period_s, 0.05f);
  EXPECT_EQ(nc.max_path_points, 16384u);  // at least that many, whatever the map

  const map::OccupancyConfig occ = occupancy_config(cfg, MapExtent{}, nullptr);
  EXPECT_FLOAT_EQ(occ.resolution_m, 0.05f);
  EXPECT_FLOAT_EQ(occ.width_m, 12.f);
  EXPECT_FLOAT_EQ(occ.height_m, 8.f);
  EXPECT_FLOAT_EQ(occ.origin_x_m, -6.f);
}

// The evidence model's settings: perception.* and map.hit/miss/thresholds reach the grid.
TEST(RunSetup, EvidenceSettingsLandInTheOccupancyConfig) {
  const RunConfig d;
  const map::OccupancyConfig def = occupancy_config(d, MapExtent{0.f, 0.f, 4.f, 4.f}, nullptr);
  EXPECT_EQ(def.hit, 4);  // accumulated over frames: two full-weight frames occupy
  EXPECT_EQ(def.occupied_above, 5);
  EXPECT_EQ(def.miss, 2);
  EXPECT_EQ(def.min_support, 3);
  const RunConfig cfg = run_config(
      "perception:\n  sigma_d_px: 0.25\n  max_sigma_z_m: 0.5\n  full_weight_sigma_m: 0.1\n  max_jump_px: 2\n"
      "  jump_radius_px: 3\n  min_support: 5\nmap:\n  hit: 6\n  miss: 2\n  occupied_above: 11\n  free_below: -4\n");
  EXPECT_DOUBLE_EQ(cfg.sigma_d_px, 0.25);
  EXPECT_DOUBLE_EQ(cfg.max_sigma_z_m, 0.5);
  EXPECT_DOUBLE_EQ(cfg.full_weight_sigma_m, 0.1);
  EXPECT_DOUBLE_EQ(cfg.max_jump_px, 2.0);
  EXPECT_EQ(cfg.jump_radius_px, 3);
  const map::OccupancyConfig occ = occupancy_config(cfg, MapExtent{0.f, 0.f, 4.f, 4.f}, nullptr);
  EXPECT_EQ(occ.min_support, 5);
  EXPECT_EQ(occ.hit, 6);
  EXPECT_EQ(occ.miss, 2);
  EXPECT_EQ(occ.occupied_above, 11);
  EXPECT_EQ(occ.free_below, -4);
  EXPECT_NE(refusal([] { run_config("perception:\n  jump_radius_px: 9\n"); }).find("perception.jump_radius_px"),
            std::string::npos);
}

// The depth model reaches perception: the usable range sqrt(max_sigma_z f B / sigma_d) and the
// full-weight range sqrt(full_weight_sigma f B / sigma_d) (f B = 19.2 px m), the latter on the grid.
TEST(RunSetup, TheDepthModelSetsPerceptionsRangesFromTheCamera) {
  hal::CameraInfo info;
  info.kind = hal::FrameKind::kDisparity;
  info.format = hal::PixelFormat::kDisparity16;
  info.width = 64;
  info.height = 48;
  RunPorts ports;
  ports.reproject.f_px = 160.f;
  ports.reproject.cx_px = 31.5f;
  ports.reproject.cy_px = 23.5f;
  ports.reproject.baseline_m = 0.12f;
  ports.reproject.max_depth_m = 20.f;
  const BoardConfig b = load_board("sim");
  RunConfig cfg;
  Perception p;
  p.init(info, ports, b, cfg);
  EXPECT_NEAR(p.usable_range_m(), std::sqrt(0.2 * 19.2 / 0.5), 1e-4);
  EXPECT_NEAR(p.full_weight_range_m(), std::sqrt(0.05 * 19.2 / 0.5), 1e-4);
  std::uint32_t cells = 0;
  p.init_map(occupancy_config(cfg, MapExtent{0.f, 0.f, 4.f, 4.f}, nullptr), nullptr, &cells);
  EXPECT_NEAR(p.grid().config().full_weight_range_m, p.full_weight_range_m(), 1e-6);
  cfg.sigma_d_px = 0.0;  // no model: the depth limit and the core filter's range (12 m) decide
  Perception q;
  q.init(info, ports, b, cfg);
  EXPECT_FLOAT_EQ(q.usable_range_m(), 12.f);
  EXPECT_FLOAT_EQ(q.full_weight_range_m(), 0.f);
}

TEST(RunSetup, WithoutAMapSizeTheExtentIsTheFallbackOnCellEdges) {
  const RunConfig cfg = run_config("map:\n  resolution_m: 0.5\n");
  const map::OccupancyConfig occ = occupancy_config(cfg, MapExtent{-1.2f, -0.2f, 3.1f, 2.0f}, nullptr);
  EXPECT_FLOAT_EQ(occ.origin_x_m, -1.5f);
  EXPECT_FLOAT_EQ(occ.origin_y_m, -0.5f);
  EXPECT_FLOAT_EQ(occ.width_m, 5.0f);   // -1.5 .. 3.5
  EXPECT_FLOAT_EQ(occ.height_m, 2.5f);  // -0.5 .. 2.0
}

TEST(RunSetup, BoardValuesLandInTheStageConfigs) {
  const BoardConfig b = board(
      "name: t\ncamera:\n  height_m: 0.7\n  pitch_deg: 0\nrobot:\n  radius_m: 0.3\n  height_m: 1.0\n  track_m: 0.5\n"
      "  wheel_radius_m: 0.1\n");
  EXPECT_EQ(b.name, "t");
  const control::DiffDriveConfig k = kinematics_config(b);
  EXPECT_DOUBLE_EQ(k.track_width_m, 0.5f);
  EXPECT_DOUBLE_EQ(k.wheel_radius_m, 0.1f);
  const pipeline::CoreConfig core = core_config(b, 1000);
  EXPECT_FLOAT_EQ(core.obstacle.ceiling_m, 1.2f);  // the robot's height and a margin
  EXPECT_EQ(core.max_input_points, 1000u);
  const cloud::RigidTransform t = camera_to_robot(b);
  EXPECT_NEAR(t.t.z(), 0.7, 1e-6);
  const plan::NavigatorConfig nc = navigator_config(b, RunConfig{}, motion_limits(b, RunConfig{}), 0.1, 100);
  EXPECT_FLOAT_EQ(nc.inflation.robot_radius_m, 0.3f);
  EXPECT_FLOAT_EQ(nc.inflation.unknown_shadow_m, 0.0f);  // off unless asked for
  const RunConfig shadow = run_config("planner:\n  unknown_shadow_m: 0.3\n");
  EXPECT_FLOAT_EQ(navigator_config(b, shadow, motion_limits(b, shadow), 0.1, 100).inflation.unknown_shadow_m, 0.3f);
  // The local planner's hard margin and the stale radius: on by default, each settable.
  EXPECT_FLOAT_EQ(nc.teb.collision_margin_m, 0.03f);
  EXPECT_FLOAT_EQ(occupancy_config(RunConfig{}, MapExtent{0.f, 0.f, 4.f, 4.f}, nullptr).stale_radius_m, 0.4f);
  const RunConfig off = run_config("planner:\n  collision_margin_m: 0\nmap:\n  stale_radius_m: 0\n");
  EXPECT_FLOAT_EQ(navigator_config(b, off, motion_limits(b, off), 0.1, 100).teb.collision_margin_m, 0.0f);
  EXPECT_FLOAT_EQ(occupancy_config(off, MapExtent{0.f, 0.f, 4.f, 4.f}, nullptr).stale_radius_m, 0.0f);
  EXPECT_NE(refusal([] { run_config("planner:\n  collision_margin_m: 0.6\n"); }).find("planner.collision_margin_m"), std::string::npos);
  EXPECT_NE(refusal([] { run_config("map:\n  stale_radius_m: -1\n"); }).find("map.stale_radius_m"), std::string::npos);
}

TEST(RunSetup, BadValuesAreRefusedNamingTheKey) {
  EXPECT_NE(refusal([] { run_config("control:\n  rate_hz: 0.5\n"); }).find("control.rate_hz"), std::string::npos);
  EXPECT_NE(refusal([] { run_config("compute: tpu\n"); }).find("compute"), std::string::npos);
  EXPECT_NE(refusal([] { run_config("camera:\n  resume_frames: x\n"); }).find("camera.resume_frames"), std::string::npos);
  EXPECT_NE(refusal([] { run_config("planner:\n  speed: 1\n"); }).find("speed"), std::string::npos);
  EXPECT_NE(refusal([] { board("name: t\nrobot:\n  radius_m: 9\n"); }).find("robot.radius_m"), std::string::npos);
  // The status LED needs both its chip and its line.
  EXPECT_NE(refusal([] { board("name: t\ngpio:\n  led_line: 3\n"); }).find("gpio.led_line"), std::string::npos);
  EXPECT_NE(refusal([] { board("name: t\ngpio:\n  led_chip: c\n"); }).find("gpio.led_chip"), std::string::npos);
  EXPECT_EQ(refusal([] { run_config("control:\n  rate_hz: 20\n"); }), "");
}

TEST(RunSetup, CombinationsTheStagesRefuseAreConfigFileErrors) {
  BoardConfig b = load_board("sim");
  b.wheel_radius_m = 0.f;
  EXPECT_NE(refusal([&] { kinematics_config(b); }).find("board robot geometry"), std::string::npos);
  RunConfig cfg;
  cfg.resolution_m = 0.0;
  EXPECT_NE(refusal([&] { occupancy_config(cfg, MapExtent{}, nullptr); }).find("map: invalid occupancy setting"),
            std::string::npos);
  // A slow robot's band cannot hold the planning horizon: the planner's setting is named.
  MotionLimits slow = motion_limits(load_board("sim"), RunConfig{});
  slow.v_max_mps = 0.05;
  EXPECT_NE(refusal([&] { navigator_config(load_board("sim"), RunConfig{}, slow, 0.1, 100); }).find("planner: invalid setting capacity"),
            std::string::npos);
}

}  // namespace
}  // namespace stereonav::app::test
