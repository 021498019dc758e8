// The run's recording (--record FILE.mcap; docs/recording.md): the recorder made and its topics
// added at init, what each cycle and each setpoint hands it, its counts at the end. The loop's
// side only copies into the recorder's ring (out/recorder.h): no allocation, never a wait.
#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "run/can_tap.h"
#include "run/exit_status.h"
#include "run/loop_impl.h"

namespace stereonav::app {

void RunLoop::Impl::init_recording() {
  if (cfg.record_path.empty() && cfg.live_endpoint.empty()) return;
  rec = std::make_unique<Recorder>();
  RecorderLimits limits;
  // The largest message: a disparity image as 16-bit, in base64, with its JSON around it.
  const hal::CameraInfo& info = ports.camera->info();
  const std::size_t pixels = static_cast<std::size_t>(info.width) * static_cast<std::size_t>(info.height);
  limits.encoded_bytes = std::max<std::size_t>(limits.encoded_bytes, pixels * 2 * 4 / 3 + 4096);
  limits.ring_bytes = std::max<std::size_t>(limits.ring_bytes, pixels * 2 * 16);
  if (!rec->open(cfg.record_path, limits)) throw StartError("--record: " + rec->error());
  if (!cfg.live_endpoint.empty()) {
    std::string address, error;
    int port = 0;
    if (!parse_live_endpoint(cfg.live_endpoint, &address, &port, &error)) throw ConfigFileError(error);
    live = std::make_unique<LiveServer>();
    LiveLimits ll;
    ll.largest_message = limits.encoded_bytes;
    if (!live->open(address, port, ll, &error)) throw StartError(error);
    live_endpoint = "ws://" + address + ":" + std::to_string(live->port());
    rec->set_sink(live.get());
  }
  if (!add_run_topics(*rec, &rt)) throw StartError("--record: " + rec->error());
  // What replay rebuilds the run from: the command's setup, the camera, the loop's period.
  std::vector<std::pair<std::string, std::string>> setup = cfg.record_setup;
  setup.emplace_back("format", "1");
  setup.emplace_back("period_ns", std::to_string(period_ns));
  setup.emplace_back("images_every", std::to_string(cfg.record_images_every));
  setup.emplace_back("camera_kind", info.kind == hal::FrameKind::kStereoPair ? "pair" : info.kind == hal::FrameKind::kDisparity ? "disparity" : "mono");
  setup.emplace_back("camera_width", std::to_string(info.width));
  setup.emplace_back("camera_height", std::to_string(info.height));
  char scale[32];
  std::snprintf(scale, sizeof scale, "%.17g", info.disparity_scale);
  setup.emplace_back("camera_disparity_scale", scale);
  setup.emplace_back("camera_description", info.description);
  setup.emplace_back("pose_source", ports.pose != nullptr ? "board" : "odometry");
  setup.emplace_back("compute", cfg.compute);
  setup.emplace_back("perception", wants_worker() || cfg.perception_thread == "replay-worker" ? "worker" : "inline");
  if (!rec->add_metadata("stereonav.replay", setup)) throw StartError("--record: " + rec->error());
  const cloud::RigidTransform& s2r = perception.sensor_to_robot();
  const Eigen::Quaternionf q(s2r.R);
  camera_xyz[0] = s2r.t.x();
  camera_xyz[1] = s2r.t.y();
  camera_xyz[2] = s2r.t.z();
  camera_xyzw[0] = q.x();
  camera_xyzw[1] = q.y();
  camera_xyzw[2] = q.z();
  camera_xyzw[3] = q.w();
  rec->start();
  if (live) live->start();
  if (ports.can_tap != nullptr) ports.can_tap->attach(rec.get(), rt.can, ports.clock);
  set_log_sink(
      [](void* ctx, const char* line) {
        auto* m = static_cast<RunLoop::Impl*>(ctx);
        post_log(*m->rec, m->rt.log, m->record_time(m->ports.clock->now_ns()), line);
      },
      this);
  if (!cfg.record_path.empty()) {
    std::snprintf(text, sizeof text, "recording: %s (images every %d frame%s)", cfg.record_path.c_str(),
                  cfg.record_images_every, cfg.record_images_every == 1 ? "" : "s");
    log_line(text);
  }
  if (live) {
    std::snprintf(text, sizeof text, "live view: %s (Foxglove WebSocket, foxglove.websocket.v1)%s", live_endpoint.c_str(),
                  ports.simulated_time && cfg.live_paced ? "; simulated time paced to real time" : "");
    log_line(text);
  }
}

void RunLoop::Impl::record_cycle(std::int64_t now_ns, bool frame_ok, bool perceived) {
  Recorder& r = *rec;
  const std::uint64_t t = record_time(now_ns);
  post_replay_cycle(r, rt.replay, t, cycle_in);
  const hal::StereoFrame& f = perception.frame();
  const std::uint64_t ft = record_time(f.timestamp_ns);
  // The camera's images of every grabbed frame (replay's input), decimated by --record-images;
  // what perception made of it (the matcher's disparity, the clouds) when it was perceived.
  const bool images = frame_ok && record_frames++ % static_cast<std::uint64_t>(cfg.record_images_every) == 0;
  if (images) {
    if (f.left.data != nullptr && f.left.format == hal::PixelFormat::kMono8) {
      post_mono8(r, rt.left, ft, f.left.data, f.left.width, f.left.height, f.left.stride, "camera");
    }
    if (f.right.data != nullptr && f.right.format == hal::PixelFormat::kMono8) {
      post_mono8(r, rt.right, ft, f.right.data, f.right.width, f.right.height, f.right.stride, "camera");
    }
    if (perception.stereo_front() == nullptr && f.disparity.data != nullptr) {
      post_disparity16(r, rt.disparity, ft, f.disparity.data, false, perception.disparity_scale(), f.disparity.width,
                       f.disparity.height, f.disparity.stride, "camera");
      // In 1/16 px the camera's own values may not come back exactly: replay takes these.
      if (perception.disparity_scale() != 16.f) {
        post_disparity16(r, rt.disparity_raw, ft, f.disparity.data, false, 16.f, f.disparity.width, f.disparity.height,
                         f.disparity.stride, "camera");
      }
    }
  }
  if (perceived) {
    // Stamped with the perceived frame's capture (with the worker: an earlier frame than the one
    // grabbed in this cycle).
    const std::uint64_t pt = record_time(perception.frame_stamp_ns());
    const stereo::StereoPipeline* sp = perception.stereo_front();
    if (images && sp != nullptr) {
      const cv::Mat& d = sp->disparity();
      post_disparity16(r, rt.disparity, pt, d.data, true, 16.f, d.cols, d.rows, d.step[0], "camera");
    }
    if (const pipeline::CoreFrame* core = perception.core_frame()) {
      const cloud::PointCloud& o = core->obstacle_points;
      const cloud::PointCloud& fl = core->floor_points;
      post_points(r, rt.obstacles, pt, o.x(), o.y(), o.z(), o.size(), "base_link");
      post_points(r, rt.floor, pt, fl.x(), fl.y(), fl.z(), fl.size(), "base_link");
    }
  }
  const Pose2 p = pose();
  post_odom(r, rt.odom, t, p);
  post_tf(r, rt.tf, t, p, camera_xyz, camera_xyzw);
  // The map at most once a second, when it changed.
  if (perception.map_version() != record_map_version && now_ns >= next_map_record_ns) {
    record_map_version = perception.map_version();
    next_map_record_ns = now_ns + 1000000000;
    post_grid(r, rt.map, t, perception.states());
  }
  const RecorderCounts c = r.counts();
  if (c.stopped && !record_stop_logged) {
    record_stop_logged = true;
    std::snprintf(text, sizeof text, "recording stopped at t=%.2fs (the robot goes on): see summary.json record",
                  seconds(now_ns));
    log_line(text);
  }
}

void RunLoop::Impl::record_setpoint(std::int64_t now_ns, const Twist2d& cmd, const double axis_turns_s[2]) {
  Recorder& r = *rec;
  const std::uint64_t t = record_time(now_ns);
  post_cmd_vel(r, rt.cmd_vel, t, cmd.v_mps, cmd.omega_radps, axis_turns_s);
  if (!has_goal || !nav_status.has_path) return;
  if (nav_status.replanned != plan::ReplanReason::kNone) {
    const auto& path = nav->planner().path();
    post_poses_by(r, rt.plan_global, t, path.size(), [&](std::size_t i) {
      // Heading along the path (towards the next point; the last keeps the previous heading).
      const std::size_t a = i + 1 < path.size() ? i : (i > 0 ? i - 1 : i), b = a + 1 < path.size() ? a + 1 : a;
      const float yaw = std::atan2(path[b].y_m - path[a].y_m, path[b].x_m - path[a].x_m);
      return Pose2{path[i].x_m, path[i].y_m, yaw};
    });
  }
  const plan::TebPlanner& teb = nav->local();
  post_poses_by(r, rt.plan_local, t, teb.band_size(), [&](std::size_t i) { return teb.band_pose(i); });
}

void RunLoop::Impl::end_recording() {
  if (!rec) return;
  set_log_sink(nullptr, nullptr);
  if (ports.can_tap != nullptr) ports.can_tap->attach(nullptr, -1, nullptr);
  rec->stop();
  if (live) {
    live->stop();
    const LiveCounts l = live->counts();
    std::snprintf(text, sizeof text, "live view: %llu clients (%llu refused), %llu messages sent, %llu dropped for slow clients",
                  static_cast<unsigned long long>(l.clients), static_cast<unsigned long long>(l.clients_refused),
                  static_cast<unsigned long long>(l.messages_sent), static_cast<unsigned long long>(l.messages_dropped));
    log_line(text);
  }
  if (cfg.record_path.empty()) return;
  const RecorderCounts c = rec->counts();
  std::snprintf(text, sizeof text, "recording: %s: %llu messages, %llu dropped, %llu bytes%s%s", cfg.record_path.c_str(),
                static_cast<unsigned long long>(c.messages), static_cast<unsigned long long>(c.dropped),
                static_cast<unsigned long long>(c.bytes), rec->error().empty() ? "" : "; ", rec->error().c_str());
  log_line(text);
}

}  // namespace stereonav::app
