// summary.json and the run picture.
#include "run/outputs.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "out/json_writer.h"
#include "run/loop.h"
#include "run/stage_stats.h"
#include "run/version.h"
#include "out/picture_canvas.h"
#include "stereonav/io/png.h"

namespace stereonav::app {

void write_summary_json(const std::string& path, const RunReport& r) {
  JsonWriter w;
  w.begin_object();
  w.value("reached", r.reached);
  if (!r.reached) w.value("reason", r.reason);
  w.value("time_s", r.time_s);
  w.value("path_length_m", r.path_length_m);
  w.value("min_clearance_m", r.min_clearance_m);
  w.value("collisions", static_cast<std::uint64_t>(r.collisions));
  w.value("frames", r.frames);
  w.value("fps", r.fps);
  w.value("heap_allocations_after_init", r.heap_allocations_after_init);
  w.begin_object("camera");
  w.value("mode", r.camera_mode);
  w.value("width", static_cast<std::uint64_t>(r.camera_width));
  w.value("height", static_cast<std::uint64_t>(r.camera_height));
  w.value("matcher", r.camera_matcher);
  w.value("fps", r.time_s > 0.0 ? static_cast<double>(r.frames) / r.time_s : 0.0);  // on the loop's clock
  w.end_object();
  w.begin_object("loop");
  w.value("rate_hz", r.loop_rate_hz);
  w.value("periods", r.loop_periods);
  w.value("period_ms_p50", r.period_ms_p50);
  w.value("period_ms_p99", r.period_ms_p99);
  w.value("period_ms_max", r.period_ms_max);
  w.value("overruns", r.overruns);
  w.begin_object("realtime");
  w.value("memory_locked", r.rt_memory_locked);
  w.value("priority", static_cast<std::int64_t>(r.rt_priority));
  w.value("cpu", static_cast<std::int64_t>(r.rt_cpu));
  w.end_object();
  w.end_object();
  {
    const ReactionReport& x = r.reaction;
    w.begin_object("reaction");
    w.value("events", x.events);
    w.value("p50_ms", x.p50_ms);
    w.value("max_ms", x.max_ms);
    w.value("appeared", x.appeared);
    w.value("unmapped", x.unmapped);
    w.value("unreacted", x.unreacted);
    w.value("dropped", x.dropped);
    w.value("mapped_p50_ms", x.mapped_p50_ms);
    w.value("cycles_max", x.cycles_max);
    w.end_object();
  }
  if (r.stages != nullptr) r.stages->write(w);
  if (r.has_live) {
    w.begin_object("live");
    w.value("endpoint", r.live_endpoint);
    w.value("clients", r.live_clients);
    w.value("clients_refused", r.live_refused);
    w.value("messages_sent", r.live_sent);
    w.value("messages_dropped", r.live_dropped);
    w.value("bytes_sent", r.live_bytes);
    w.value("allocations", r.live_allocations);
    w.end_object();
  }
  if (r.has_record) {
    w.begin_object("record");
    w.value("file", r.record_file);
    w.value("messages", r.record_messages);
    w.value("dropped", r.record_dropped);
    w.value("bytes", r.record_bytes);
    w.value("stopped", r.record_stopped);
    w.value("error", r.record_error);
    w.end_object();
  }
  if (r.has_map_quality) {
    const MapQualityReport& q = r.map_quality;
    w.begin_object("map_quality");
    w.value("occupied_cells", static_cast<std::uint64_t>(q.occupied_cells));
    w.value("false_occupied_cells", static_cast<std::uint64_t>(q.false_occupied_cells));
    w.value("precision", q.precision);
    w.value("seen_cells", static_cast<std::uint64_t>(q.seen_cells));
    w.value("missed_cells", static_cast<std::uint64_t>(q.missed_cells));
    w.value("recall", q.recall);
    w.end_object();
  }
  w.begin_array("state_changes");
  for (std::size_t k = 0; k < r.change_count; ++k) {
    const StateChange& c = r.changes[k];
    w.begin_object();
    w.value("t_s", c.t_s);
    w.value("from", to_string(c.from));
    w.value("to", to_string(c.to));
    w.value("reason", std::string(c.reason));
    w.end_object();
  }
  w.end_array();
  w.value("state_changes_dropped", r.changes_dropped);
  w.begin_object("stereonav");  // which build ran (stereonav --version)
  w.value("version", version());
  w.value("git", git_describe());
  w.end_object();
  w.value("board", r.board);
  w.value("scenario", r.scenario);
  w.value("wall_s", r.wall_s);
  if (r.has_goal) {
    w.begin_array("goal");
    w.value(nullptr, static_cast<double>(r.goal_x_m));
    w.value(nullptr, static_cast<double>(r.goal_y_m));
    w.end_array();
  } else {
    w.null("goal");
  }
  w.value("goal_reachable", r.goal_reachable);
  w.begin_array("path_end");
  w.value(nullptr, static_cast<double>(r.closest_x_m));
  w.value(nullptr, static_cast<double>(r.closest_y_m));
  w.end_array();
  w.begin_array("final_pose");
  w.value(nullptr, static_cast<double>(r.final_pose.x_m));
  w.value(nullptr, static_cast<double>(r.final_pose.y_m));
  w.value(nullptr, static_cast<double>(r.final_pose.yaw_rad));
  w.end_array();
  w.value("distance_to_goal_m", r.distance_to_goal_m);
  w.value("replans", static_cast<std::uint64_t>(r.replans));
  w.begin_object("counters");
  w.value("cycles", r.cycles);
  w.value("overruns", r.overruns);
  w.value("frame_timeouts", r.frame_timeouts);
  w.value("frames_degraded", r.frames_degraded);
  w.value("setpoints", r.setpoints);
  w.value("can_sent", r.can_sent);
  w.value("can_received", r.can_received);
  w.value("can_errors", r.can_errors);
  w.value("frames_perceived", r.frames_perceived);
  w.value("frames_failed", r.frames_failed);
  w.value("frames_failed_stereo", r.frames_failed_stereo);
  w.value("frames_failed_reprojection", r.frames_failed_reprojection);
  w.value("frames_failed_pipeline", r.frames_failed_pipeline);
  w.value("frames_failed_integrate", r.frames_failed_integrate);
  w.value("frames_future_stamp", r.frames_future_stamp);
  w.value("compute_fallbacks", r.compute_fallbacks);
  w.value("frames_skipped", r.frames_skipped);
  w.end_object();
  w.value("perception_thread", std::string(r.perception_worker ? "worker" : "inline"));
  if (!r.map_loaded.empty()) {
    w.value("map_loaded", r.map_loaded);
    w.value("prior_cells_loaded", static_cast<std::uint64_t>(r.prior_cells_loaded));
  }
  w.begin_array("files");
  for (const std::string& f : r.files) w.value(nullptr, f);
  w.end_array();
  w.end_object();
  std::ofstream out(path);
  out << w.str() << "\n";
  if (!out) throw std::runtime_error("cannot write " + path);
}

// Colours: occupied black, unknown grey, free white, inflation shading toward blue, lethal pink;
// true obstacle outlines dark green; global path red; TEB band orange; driven trajectory blue;
// start green disc, goal magenta cross, pushes yellow.
void write_run_picture(const std::string& path, const PictureInput& in) {
  const map::StateGrid& states = *in.states;
  const map::GridGeometry& g = states.geometry();
  const int side = g.width > g.height ? g.width : g.height;
  int scale = side >= 900 ? 1 : (900 + side - 1) / side;
  scale = scale > 8 ? 8 : scale;
  const int w = g.width * scale, h = g.height * scale;
  Canvas c(w, h);
  const plan::Costmap& cm = in.nav->costmap();
  const bool have_costs = cm.geometry().width == g.width && cm.geometry().height == g.height;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const map::CellState s = states.at(i, j);
      const std::uint8_t cost = have_costs ? cm.costs().at(i, j) : plan::cost::kFree;
      Rgb col = s == map::CellState::kOccupied ? Rgb{0, 0, 0}
                                              : (s == map::CellState::kUnknown ? Rgb{205, 205, 205} : Rgb{255, 255, 255});
      if (s != map::CellState::kOccupied) {
        if (cost == plan::cost::kLethal) {
          col = {255, 175, 175};
        } else if (cost > plan::cost::kFree && cost <= plan::cost::kMaxInflated) {
          const double t = static_cast<double>(cost) / plan::cost::kMaxInflated;
          col = {static_cast<std::uint8_t>(col.r - 110 * t), static_cast<std::uint8_t>(col.g - 60 * t), col.b};
        }
      }
      for (int y = 0; y < scale; ++y) {
        for (int x = 0; x < scale; ++x) c.set(i * scale + x, (g.height - 1 - j) * scale + y, col);
      }
    }
  }
  auto px = [&](float xm, float ym, double* x, double* y) {
    float gx, gy;
    g.world_to_grid(xm, ym, &gx, &gy);
    *x = gx * scale;
    *y = (g.height - gy) * scale;
  };
  const double thick = scale >= 3 ? 2.0 : 1.0;
  for (std::size_t k = 0; k + 3 < in.truth_boxes_xyxy.size(); k += 4) {
    double x0, y0, x1, y1;
    px(in.truth_boxes_xyxy[k], in.truth_boxes_xyxy[k + 1], &x0, &y0);
    px(in.truth_boxes_xyxy[k + 2], in.truth_boxes_xyxy[k + 3], &x1, &y1);
    const Rgb green{0, 120, 60};
    c.line(x0, y0, x1, y0, green, 1);
    c.line(x1, y0, x1, y1, green, 1);
    c.line(x1, y1, x0, y1, green, 1);
    c.line(x0, y1, x0, y0, green, 1);
  }
  const auto& plan_path = in.nav->planner().path();
  for (std::size_t k = 1; k < plan_path.size(); ++k) {
    double x0, y0, x1, y1;
    px(plan_path[k - 1].x_m, plan_path[k - 1].y_m, &x0, &y0);
    px(plan_path[k].x_m, plan_path[k].y_m, &x1, &y1);
    c.line(x0, y0, x1, y1, {220, 0, 0}, thick);
  }
  for (std::size_t k = 1; k < in.trajectory_size; ++k) {
    double x0, y0, x1, y1;
    px(in.trajectory[k - 1].x_m, in.trajectory[k - 1].y_m, &x0, &y0);
    px(in.trajectory[k].x_m, in.trajectory[k].y_m, &x1, &y1);
    if (std::hypot(x1 - x0, y1 - y0) > 4.0 * scale) continue;  // a push: drawn as a marker instead
    c.line(x0, y0, x1, y1, {0, 70, 230}, thick);
  }
  const plan::TebPlanner& teb = in.nav->local();
  for (std::size_t k = 0; k < teb.band_size(); ++k) {
    const Pose2 b = teb.band_pose(k);
    double x, y;
    px(b.x_m, b.y_m, &x, &y);
    c.disk(x, y, 1.0 + 0.4 * scale, {255, 140, 0});
  }
  for (std::size_t k = 0; k + 1 < in.push_points_xy.size(); k += 2) {
    double x, y;
    px(in.push_points_xy[k], in.push_points_xy[k + 1], &x, &y);
    c.circle(x, y, 1.5 + 1.5 * scale, {230, 200, 0});
    c.disk(x, y, 1.0 + 0.5 * scale, {230, 200, 0});
  }
  double sx, sy;
  px(in.start.x_m, in.start.y_m, &sx, &sy);
  c.disk(sx, sy, 2.0 + scale, {0, 170, 0});
  if (in.trajectory_size > 0) {
    const Pose2 e = in.trajectory[in.trajectory_size - 1];
    double ex, ey;
    px(e.x_m, e.y_m, &ex, &ey);
    c.circle(ex, ey, in.robot_radius_m / g.resolution_m * scale, {0, 70, 230});
  }
  if (in.has_goal) {
    double gx, gy;
    px(in.goal_x_m, in.goal_y_m, &gx, &gy);
    const double arm = 2.0 + 1.5 * scale;
    c.line(gx - arm, gy - arm, gx + arm, gy + arm, {200, 0, 200}, thick);
    c.line(gx - arm, gy + arm, gx + arm, gy - arm, {200, 0, 200}, thick);
  }
  io::write_png(path, w, h, 3, c.data());
}

void write_trajectory_tum(const std::string& path, const double* stamps_s, const Pose2* poses, std::size_t n) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path);
  std::fputs("# stereonav driven trajectory (TUM format): timestamp tx ty tz qx qy qz qw\n", f);
  for (std::size_t k = 0; k < n; ++k) {
    const double half = 0.5 * static_cast<double>(poses[k].yaw_rad);
    std::fprintf(f, "%.9f %.6f %.6f 0 0 0 %.9f %.9f\n", stamps_s[k], static_cast<double>(poses[k].x_m),
                 static_cast<double>(poses[k].y_m), std::sin(half), std::cos(half));
  }
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error("cannot write " + path);
}

}  // namespace stereonav::app
