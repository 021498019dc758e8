// `stereonav replay`'s ports (compose_replay.h): the recording decoded at init, then served cycle
// by cycle from fixed tables.
#include "run/compose_replay.h"

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <vector>

#include "out/record_topics.h"
#include "run/can_tap.h"
#include "run/compose_hw.h"
#include "run/compose_sim.h"
#include "run/drive_config.h"
#include "run/scenario_file.h"
#include "stereonav/hal/clock.h"
#include "stereonav/hal/gpio.h"
#include "stereonav/hal/motor/odrive_drive.h"
#include "stereonav/io/json_reader.h"
#include "stereonav/io/mcap_reader.h"
#include "stereonav/io/yaml_subset.h"

namespace stereonav::app {
namespace {

namespace json = io::json;

struct RecordedFrame {
  std::int64_t stamp_ns = 0;
  std::vector<std::uint8_t> left, right, disparity;  // tightly packed rows
};

struct RecordedRx {
  std::int64_t stamp_ns = 0;
  hal::CanFrame frame;
};

std::string meta(const std::map<std::string, std::string>& m, const char* key, bool required = true) {
  const auto it = m.find(key);
  if (it == m.end()) {
    if (required) throw ConfigFileError(std::string("replay: the recording's setup has no '") + key + "'");
    return "";
  }
  return it->second;
}

std::uint8_t bus_state(const std::string& s) {
  if (s == "active") return static_cast<std::uint8_t>(hal::CanBusState::kActive);
  if (s == "warning") return static_cast<std::uint8_t>(hal::CanBusState::kErrorWarning);
  if (s == "passive") return static_cast<std::uint8_t>(hal::CanBusState::kErrorPassive);
  if (s == "bus_off") return static_cast<std::uint8_t>(hal::CanBusState::kBusOff);
  return static_cast<std::uint8_t>(hal::CanBusState::kDown);
}

std::uint8_t frame_status(const std::string& s) {
  if (s == "ok") return static_cast<std::uint8_t>(hal::FrameStatus::kOk);
  if (s == "timeout") return static_cast<std::uint8_t>(hal::FrameStatus::kTimeout);
  if (s == "incomplete") return static_cast<std::uint8_t>(hal::FrameStatus::kIncomplete);
  return static_cast<std::uint8_t>(hal::FrameStatus::kDisconnected);
}

ReplayCycleRaw decode_cycle(const json::Value& v) {
  ReplayCycleRaw c;
  c.cycle = v.at("cycle").uint64();
  c.now_ns = v.at("now_ns").int64();
  c.frame_status = frame_status(v.at("frame").string());
  if (c.frame_status == 0) {
    c.frame_stamp_ns = v.at("frame_stamp_ns").int64();
    c.frame_sequence = v.at("frame_sequence").uint64();
  }
  if (const json::Value* p = v.find("pose")) {
    c.has_pose = 1;
    c.pose.x_m = static_cast<float>(p->at("x").number());
    c.pose.y_m = static_cast<float>(p->at("y").number());
    c.pose.yaw_rad = static_cast<float>(p->at("yaw").number());
    c.v_mps = static_cast<float>(p->at("v").number());
    c.omega_radps = static_cast<float>(p->at("omega").number());
  }
  if (const json::Value* e = v.find("estop")) {
    c.has_estop = 1;
    c.estop_read = e->at("read").flag() ? 1 : 0;
    c.estop_asserted = e->at("asserted").flag() ? 1 : 0;
  }
  if (const json::Value* b = v.find("bus")) {
    c.has_bus = 1;
    c.bus_state = bus_state(b->string());
  }
  if (const json::Value* lost = v.find("events_lost")) c.events_lost = lost->flag() ? 1 : 0;
  if (const json::Value* w = v.find("worker_result")) c.worker_result = w->flag() ? 1 : 0;
  for (const json::Value& e : v.at("events").array()) {
    if (c.events >= 4) break;
    ReplayEvent& r = c.event[c.events++];
    const std::string& k = e.at("kind").string();
    r.kind = k == "goal" ? 1 : k == "rearm" ? 2 : 3;
    if (r.kind == 1) {
      r.x_m = static_cast<float>(e.at("x").number());
      r.y_m = static_cast<float>(e.at("y").number());
    }
  }
  return c;
}

json::Value parse_message(const io::McapReader::Message& m) {
  return json::parse(std::string_view(reinterpret_cast<const char*>(m.data), m.size));
}

// A RawImage's pixels, tightly packed, checked against the camera's size.
std::vector<std::uint8_t> decode_image(const io::McapReader::Message& m, int width, int height, std::size_t bpp,
                                       const char* topic) {
  const json::Value v = parse_message(m);
  const std::size_t row = static_cast<std::size_t>(width) * bpp;
  if (v.at("width").int64() != width || v.at("height").int64() != height ||
      static_cast<std::size_t>(v.at("step").int64()) != row) {
    throw ConfigFileError(std::string("replay: ") + topic + " images are not the camera's size");
  }
  std::vector<std::uint8_t> px(row * static_cast<std::size_t>(height));
  const std::string& b64 = v.at("data").string();
  if (json::decode_base64(b64, px.data(), px.size()) != static_cast<long long>(px.size())) {
    throw ConfigFileError(std::string("replay: an image on ") + topic + " has the wrong size");
  }
  return px;
}

}  // namespace

class ReplayBoard final : public SimHooks, public PoseSource {
 public:
  ReplayBoard(const io::McapReader& rec, const ReplaySetup& setup, bool sim_board)
      : sim_board_(sim_board), camera_(*this), bus_(*this), estop_(*this) {
    load(rec);
    clock_.set_ns(cycles_.front().now_ns);
    tap_ = std::make_unique<CanTap>(bus_);
    check_drive_safety(setup.board, setup.config);
    // The driver the board names (the sim board's is always the ODrive driver).
    if (sim_board) {
      drive_ = std::make_unique<hal::OdriveDrive>(*tap_, odrive_drive_config(setup.board, setup.config));
    } else {
      drive_ = make_board_drive(setup.board, setup.config, *tap_);
    }
  }

  // --- SimHooks: the recorded cycle for the loop's time ---
  void advance_to(std::int64_t now_ns) override {
    while (next_ < cycles_.size() && cycles_[next_].now_ns < now_ns) {
      if (diverged_[0] == 0) {
        std::snprintf(diverged_, sizeof diverged_, "cycle %llu (t=%lld ns) was skipped: the replayed loop is at %lld ns",
                      static_cast<unsigned long long>(cycles_[next_].cycle), static_cast<long long>(cycles_[next_].now_ns),
                      static_cast<long long>(now_ns));
      }
      ++next_;
    }
    cur_ = nullptr;
    event_ = 0;
    if (next_ < cycles_.size() && cycles_[next_].now_ns == now_ns) {
      cur_ = &cycles_[next_++];
      last_ = cur_;
      ++replayed_;
    } else if (next_ < cycles_.size() && diverged_[0] == 0) {
      std::snprintf(diverged_, sizeof diverged_, "the replayed loop ran a cycle at %lld ns that the recording does not have",
                    static_cast<long long>(now_ns));
    }
  }
  bool take_goal(float*, float*) override { return false; }
  bool take_rearm() override { return false; }
  bool worker_result_due() override { return cur_ != nullptr && cur_->worker_result != 0; }
  bool take_input(ReplayEvent* e) override {
    if (cur_ == nullptr || event_ >= cur_->events) return false;
    *e = cur_->event[event_++];
    return true;
  }
  std::uint32_t collisions() const override { return 0; }
  float min_clearance_m() const override { return std::nanf(""); }
  Pose2 true_pose() const override { return pose(); }
  // The run ends with the recording's last cycle.
  double time_limit_s() const override {
    return static_cast<double>(cycles_.back().now_ns - cycles_.front().now_ns) * 1e-9;
  }
  bool ends_at_goal() const override { return sim_board_; }
  std::vector<float> truth_boxes_xyxy() const override { return {}; }
  std::vector<float> push_points_xy() const override { return {}; }

  // --- PoseSource (recordings whose board had one: the sim's) ---
  Pose2 pose() const override { return last_->pose; }
  Twist2 twist() const override { return {last_->v_mps, last_->omega_radps}; }

  class Camera final : public hal::StereoCamera {
   public:
    explicit Camera(ReplayBoard& b) : b_(b) {}
    bool open(std::string*) override { return true; }
    const hal::CameraInfo& info() const override { return info_; }
    bool start(std::string*) override { return true; }
    void stop() override {}
    hal::FrameStatus grab(hal::StereoFrame& f, std::int64_t) override {
      const ReplayCycleRaw* c = b_.cur_;
      if (c == nullptr) return hal::FrameStatus::kTimeout;
      const auto s = static_cast<hal::FrameStatus>(c->frame_status);
      if (s != hal::FrameStatus::kOk) return s;
      if (next_ >= b_.frames_.size() || b_.frames_[next_].stamp_ns != c->frame_stamp_ns) {
        if (b_.diverged_[0] == 0) {
          std::snprintf(b_.diverged_, sizeof b_.diverged_, "no recorded images for the frame stamped %lld ns",
                        static_cast<long long>(c->frame_stamp_ns));
        }
        return hal::FrameStatus::kIncomplete;
      }
      const RecordedFrame& r = b_.frames_[next_++];
      copy(r.left, f.left);
      copy(r.right, f.right);
      copy(r.disparity, f.disparity);
      f.timestamp_ns = c->frame_stamp_ns;
      f.sequence = c->frame_sequence;
      ++counters_.frames_ok;
      return hal::FrameStatus::kOk;
    }
    hal::CameraCounters counters() const override { return counters_; }
    hal::CameraInfo info_;

   private:
    static void copy(const std::vector<std::uint8_t>& px, const hal::ImageView& v) {
      if (px.empty() || v.data == nullptr) return;
      const std::size_t row = px.size() / static_cast<std::size_t>(v.height);
      for (int y = 0; y < v.height; ++y) {
        std::memcpy(v.data + static_cast<std::size_t>(y) * v.stride, px.data() + static_cast<std::size_t>(y) * row, row);
      }
    }
    ReplayBoard& b_;
    std::size_t next_ = 0;
    hal::CameraCounters counters_;
  };

  // The bus as the driver saw it: the recorded received frames once the loop's time reaches
  // theirs; what the driver sends is compared with what was sent.
  class Bus final : public hal::CanBus {
   public:
    explicit Bus(ReplayBoard& b) : b_(b) {}
    hal::CanStatus send(const hal::CanFrame& f) override {
      if (tx_ >= b_.tx_.size()) {
        ++extra_;
        return hal::CanStatus::kOk;
      }
      const hal::CanFrame& r = b_.tx_[tx_++];
      ++compared_;
      const bool same = r.id == f.id && r.len == f.len && r.extended == f.extended && r.rtr == f.rtr &&
                        std::memcmp(r.data, f.data, f.len) == 0;
      if (!same) {
        if (mismatched_++ == 0) {
          std::snprintf(first_, sizeof first_, "sent frame %llu at %lld ns: id 0x%x len %u, recorded id 0x%x len %u",
                        static_cast<unsigned long long>(tx_), static_cast<long long>(b_.clock_.now_ns()), f.id, f.len,
                        r.id, r.len);
        }
      }
      return hal::CanStatus::kOk;
    }
    hal::CanStatus receive(hal::CanFrame& f) override {
      if (rx_ >= b_.rx_.size() || b_.rx_[rx_].stamp_ns > b_.clock_.now_ns()) return hal::CanStatus::kWouldBlock;
      f = b_.rx_[rx_++].frame;
      return hal::CanStatus::kOk;
    }
    hal::CanBusState state() const override {
      const ReplayCycleRaw* c = b_.last_;
      return c != nullptr && c->has_bus != 0 ? static_cast<hal::CanBusState>(c->bus_state) : hal::CanBusState::kActive;
    }
    hal::CanCounters counters() const override { return {}; }
    std::uint64_t tx_ = 0, rx_ = 0, compared_ = 0, mismatched_ = 0, extra_ = 0;
    char first_[200] = {};

   private:
    ReplayBoard& b_;
  };

  // The loop's wait for its next cycle: to the recorded time of that cycle (a real board's cycles
  // start a little late, each by its own amount), after the last one to the deadline.
  class Waiter final : public hal::Waiter {
   public:
    explicit Waiter(ReplayBoard& b) : b_(b) {}
    void wait_until_ns(std::int64_t deadline_ns) override {
      hal::FakeClock& c = b_.clock_;
      const std::int64_t t = b_.next_ < b_.cycles_.size() ? b_.cycles_[b_.next_].now_ns : deadline_ns;
      if (t > c.now_ns()) c.set_ns(t);
    }

   private:
    ReplayBoard& b_;
  };

  class Estop final : public hal::DigitalInput {
   public:
    explicit Estop(ReplayBoard& b) : b_(b) {}
    bool read(bool* asserted) override {
      const ReplayCycleRaw* c = b_.cur_;
      if (c == nullptr || c->has_estop == 0) return false;
      *asserted = c->estop_asserted != 0;
      return c->estop_read != 0;
    }

   private:
    ReplayBoard& b_;
  };

  void fill(RunPorts* p) {
    p->clock = &clock_;
    p->simulated_time = true;
    p->waiter = &waiter_;
    p->camera = &camera_;
    p->drive = drive_.get();
    p->bus = tap_.get();
    p->can_tap = tap_.get();
    p->estop = has_estop_ ? &estop_ : nullptr;
    p->pose = has_pose_ ? this : nullptr;
    p->sim = this;
  }

  ReplayReport report() const {
    ReplayReport r;
    r.cycles_recorded = cycles_.size();
    r.cycles_replayed = replayed_;
    r.frames_recorded = frames_.size();
    r.can_rx_recorded = rx_.size();
    r.can_rx_delivered = bus_.rx_;
    r.can_tx_recorded = tx_.size();
    r.can_tx_compared = bus_.compared_;
    r.can_tx_mismatched = bus_.mismatched_;
    r.can_tx_extra = bus_.extra_;
    r.diverged = diverged_;
    r.first_mismatch = bus_.first_;
    return r;
  }

 private:
  void load(const io::McapReader& rec) {
    const auto* m = rec.metadata("stereonav.replay");
    if (m == nullptr) throw ConfigFileError("replay: the recording has no stereonav.replay setup (recorded by an older stereonav?)");
    if (meta(*m, "images_every") != "1") {
      throw ConfigFileError("replay: the recording has the images of every " + meta(*m, "images_every") +
                            "th frame only; replay needs every frame (record without --record-images)");
    }
    for (const auto& msg : rec.messages_on("/replay/cycle")) cycles_.push_back(decode_cycle(parse_message(msg)));
    if (cycles_.size() < 2) throw ConfigFileError("replay: the recording has fewer than 2 cycles");
    for (std::size_t i = 0; i < cycles_.size(); ++i) {
      if (cycles_[i].cycle != i + 1) {
        throw ConfigFileError("replay: cycle " + std::to_string(i + 1) +
                              " is missing from the recording (messages dropped while recording: see its summary.json record)");
      }
      has_estop_ = has_estop_ || cycles_[i].has_estop != 0;
      if (cycles_[i].events_lost != 0) {
        throw ConfigFileError("replay: cycle " + std::to_string(i + 1) +
                              " took more operator inputs than the recording keeps per cycle (4)");
      }
    }
    has_pose_ = meta(*m, "pose_source") == "board";
    last_ = &cycles_.front();

    hal::CameraInfo& info = camera_.info_;
    const std::string kind = meta(*m, "camera_kind");
    info.kind = kind == "pair" ? hal::FrameKind::kStereoPair : kind == "disparity" ? hal::FrameKind::kDisparity : hal::FrameKind::kMono;
    info.format = info.kind == hal::FrameKind::kDisparity ? hal::PixelFormat::kDisparity16 : hal::PixelFormat::kMono8;
    info.width = std::stoi(meta(*m, "camera_width"));
    info.height = std::stoi(meta(*m, "camera_height"));
    info.disparity_scale = std::stod(meta(*m, "camera_disparity_scale"));
    info.description = "replay of " + meta(*m, "camera_description");

    // Every frame the loop grabbed, in order; the k-th "ok" cycle takes the k-th.
    const auto left = rec.messages_on("/camera/left"), right = rec.messages_on("/camera/right");
    // A disparity camera's values: in 1/16 px when its scale is 16, else as it sent them.
    const auto disp = rec.messages_on(info.disparity_scale == 16.0 ? "/stereo/disparity" : "/camera/disparity_raw");
    std::uint64_t ok = 0;
    for (const ReplayCycleRaw& c : cycles_) ok += c.frame_status == 0 ? 1u : 0u;
    const bool pair = info.kind == hal::FrameKind::kStereoPair;
    const auto& stamps = pair ? left : disp;
    if (stamps.size() != ok || (pair && right.size() != ok)) {
      throw ConfigFileError("replay: the recording has images of " + std::to_string(stamps.size()) + " of its " +
                            std::to_string(ok) + " camera frames (messages dropped while recording?)");
    }
    frames_.resize(ok);
    for (std::size_t i = 0; i < ok; ++i) {
      RecordedFrame& f = frames_[i];
      f.stamp_ns = static_cast<std::int64_t>(stamps[i].log_time_ns);
      if (pair) {
        f.left = decode_image(left[i], info.width, info.height, 1, "/camera/left");
        f.right = decode_image(right[i], info.width, info.height, 1, "/camera/right");
        if (right[i].log_time_ns != stamps[i].log_time_ns) throw ConfigFileError("replay: left and right images differ in time");
      } else {
        f.disparity = decode_image(disp[i], info.width, info.height, 2, "the disparity images");
      }
    }
    for (const auto& msg : rec.messages_on("/can")) {
      const json::Value v = parse_message(msg);
      hal::CanFrame f;
      f.id = static_cast<std::uint32_t>(v.at("id").uint64());
      f.extended = v.at("extended").flag();
      f.rtr = v.at("rtr").flag();
      const auto& data = v.at("data").array();
      f.len = static_cast<std::uint8_t>(std::min<std::size_t>(data.size(), 8));
      for (std::size_t i = 0; i < f.len; ++i) f.data[i] = static_cast<std::uint8_t>(data[i].uint64());
      if (v.at("direction").string() == "rx") {
        rx_.push_back(RecordedRx{static_cast<std::int64_t>(msg.log_time_ns), f});
      } else {
        tx_.push_back(f);
      }
    }
  }

  bool sim_board_ = true;
  hal::FakeClock clock_;
  Waiter waiter_{*this};
  std::vector<ReplayCycleRaw> cycles_;
  std::vector<RecordedFrame> frames_;
  std::vector<RecordedRx> rx_;
  std::vector<hal::CanFrame> tx_;
  std::size_t next_ = 0;
  const ReplayCycleRaw* cur_ = nullptr;   // this cycle's record (null: none for this time)
  const ReplayCycleRaw* last_ = nullptr;  // the latest record taken (the pose between cycles)
  int event_ = 0;
  std::uint64_t replayed_ = 0;
  bool has_estop_ = false, has_pose_ = false;
  char diverged_[200] = {};
  Camera camera_;
  Bus bus_;
  Estop estop_;
  std::unique_ptr<CanTap> tap_;
  std::unique_ptr<hal::WheelDrive> drive_;
};

std::shared_ptr<ReplayBoard> compose_replay(const std::string& path, ReplaySetup* setup, RunPorts* ports) {
  io::McapReader rec;
  try {
    rec.read_file(path);
  } catch (const io::McapReadError& e) {
    throw ConfigFileError(std::string("replay: ") + e.what());
  }
  const auto* m = rec.metadata("stereonav.replay");
  if (m == nullptr) throw ConfigFileError("replay: " + path + " has no stereonav.replay setup (not a `stereonav run --record` file?)");
  if (meta(*m, "format") != "1") throw ConfigFileError("replay: recording format " + meta(*m, "format") + " is not known");
  try {
    setup->board_source = meta(*m, "board");
    setup->board = parse_board(io::yaml::parse(meta(*m, "board_yaml"), "the recording's board " + setup->board_source),
                               meta(*m, "board_dir"));
    const std::string config_yaml = meta(*m, "config_yaml", false);
    if (!config_yaml.empty()) {
      setup->config = parse_run_config(io::yaml::parse(config_yaml, "the recording's config " + meta(*m, "config", false)),
                                       meta(*m, "config_dir", false));
    }
    RunConfig& c = setup->config;
    c.clear_errors = meta(*m, "clear_errors") == "1";
    const std::string goal = meta(*m, "goal", false);
    if (!goal.empty()) {
      c.has_goal = true;
      c.goal_x_m = std::strtod(goal.c_str(), nullptr);
      c.goal_y_m = std::strtod(goal.substr(goal.find(',') + 1).c_str(), nullptr);
    }
    // Inputs from outside come from the recording only; the run ends with it; nothing is kept
    // between runs.
    c.goal_file.clear();
    c.goal_socket.clear();
    // Deterministic: a run recorded with the perception worker is replayed with the worker's frame
    // hand-overs on this thread, each frame integrated in the cycle the recording says.
    c.perception_thread = meta(*m, "perception", false) == "worker" ? "replay-worker" : "inline";
    c.state_dir.clear();
    c.time_limit_s = 0.0;
    c.record_path.clear();
    c.record_setup.clear();
    if (setup->board.camera_uri == "sim:") {
      const sim::Scenario scenario = parse_scenario(meta(*m, "scenario_yaml"), "the recording's scenario");
      setup->scenario_name = scenario.name;
      if (!setup->board.can_interface.empty() && setup->board.can_interface != "sim") setup->board.can_interface.clear();
      fill_sim_setup(setup->board, setup->config, scenario, ports);
    } else {
      // A real board: its calibration as recorded (the file may not be on this machine).
      const std::string cal = meta(*m, "calibration_yaml");
      char tmpl[] = "/tmp/stereonav-replay-calibration-XXXXXX";
      const int fd = mkstemp(tmpl);
      if (fd < 0) throw ConfigFileError("replay: cannot create a temporary file for the calibration");
      const bool written = write(fd, cal.data(), cal.size()) == static_cast<ssize_t>(cal.size());
      close(fd);
      setup->board.camera_calibration = tmpl;
      try {
        if (!written) throw ConfigFileError("replay: cannot write the calibration to " + std::string(tmpl));
        fill_hw_setup(setup->board, setup->config, ports);
      } catch (...) {
        unlink(tmpl);
        throw;
      }
      unlink(tmpl);
    }
  } catch (const io::yaml::YamlError& e) {
    throw ConfigFileError(std::string("replay: the recording's setup: ") + e.what());
  } catch (const io::json::JsonError& e) {
    throw ConfigFileError(std::string("replay: ") + e.what());
  }
  std::shared_ptr<ReplayBoard> b;
  try {
    b = std::make_shared<ReplayBoard>(rec, *setup, setup->board.camera_uri == "sim:");
  } catch (const io::json::JsonError& e) {
    throw ConfigFileError(std::string("replay: a recorded message: ") + e.what());
  }
  b->fill(ports);
  return b;
}

ReplayReport replay_report(const ReplayBoard& board) { return board.report(); }

}  // namespace stereonav::app
