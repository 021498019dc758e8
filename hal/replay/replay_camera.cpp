// The replay camera (see replay_camera.h). Files are read with POSIX open/read into a buffer sized
// at open() for the largest file, so a grab makes no heap allocation (stdio's fopen would).
#include "stereonav/hal/replay/replay_camera.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <map>

#include "png_decoder.h"
#include "stereonav/hal/uri_query.h"

namespace stereonav::hal::replay {
namespace fs = std::filesystem;

namespace {

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }
bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Files of `dir` named <prefix><key>.png, by key.
std::map<std::string, std::string> png_files(const fs::path& dir, const char* prefix) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file(ec) || !starts_with(name, prefix) || !ends_with(name, ".png")) continue;
    out[name.substr(std::char_traits<char>::length(prefix), name.size() - std::char_traits<char>::length(prefix) - 4)] =
        e.path().string();
  }
  return out;
}

// Reads a whole file into `buf` (capacity `cap`) without allocating. -1 on error or when too big.
long read_file(const char* path, std::uint8_t* buf, std::size_t cap) {
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  std::size_t got = 0;
  while (true) {
    const ssize_t n = ::read(fd, buf + got, cap - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      ::close(fd);
      return -1;
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
    if (got == cap) {  // full: the file must end here
      std::uint8_t extra;
      const ssize_t more = ::read(fd, &extra, 1);
      ::close(fd);
      return more == 0 ? static_cast<long>(got) : -1;
    }
  }
  ::close(fd);
  return static_cast<long>(got);
}

}  // namespace

bool parse_replay_spec(const std::string& spec, ReplaySpec* out, std::string* error) {
  ReplaySpec r;
  const UriQuery query = split_uri_query(spec);
  r.dir = query.target;
  if (r.dir.empty()) {
    *error = "replay: needs a directory: replay:<dir>[?scale=S&rectified=0|1]";
    return false;
  }
  for (const UriParam& p : query.params) {
    if (p.key == "scale") {
      if (!parse_uri_number(p.value, &r.disparity_scale) || !(r.disparity_scale > 0.0)) {
        *error = "replay: scale must be a positive number, not '" + p.value + "'";
        return false;
      }
    } else if (p.key == "rectified") {
      if (p.value != "0" && p.value != "1") {
        *error = "replay: rectified must be 0 or 1, not '" + p.value + "'";
        return false;
      }
      r.rectified = p.value == "1";
    } else {
      *error = unknown_uri_parameter("replay: ", p.key, "scale, rectified");
      return false;
    }
  }
  *out = r;
  return true;
}

struct ReplayCamera::Impl {
  PngDecoder decoder;
  std::unique_ptr<std::uint8_t[]> file;
  std::size_t file_capacity = 0;
};

ReplayCamera::ReplayCamera(ReplaySpec spec, const CameraOptions& options, const Clock& clock, Waiter& waiter)
    : spec_(std::move(spec)), options_(options), clock_(&clock), waiter_(&waiter), impl_(new Impl) {}

ReplayCamera::ReplayCamera(ReplaySpec spec, const CameraOptions& options)
    : spec_(std::move(spec)),
      options_(options),
      own_clock_(new SteadyClock),
      own_waiter_(new SleepWaiter),
      clock_(own_clock_.get()),
      waiter_(own_waiter_.get()),
      impl_(new Impl) {}

ReplayCamera::~ReplayCamera() = default;

bool ReplayCamera::index(std::string* error) {
  const fs::path dir(spec_.dir);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    *error = "replay: '" + spec_.dir + "' is not a directory";
    return false;
  }
  first_.clear();
  second_.clear();
  const auto disparity = png_files(dir, "disparity_");
  if (!disparity.empty()) {
    info_.kind = FrameKind::kDisparity;
    for (const auto& [key, path] : disparity) first_.push_back(path);
  } else {
    auto left = png_files(dir, "left_"), right = png_files(dir, "right_");
    if (left.empty() && right.empty() && fs::is_directory(dir / "left", ec) && fs::is_directory(dir / "right", ec)) {
      left = png_files(dir / "left", "");
      right = png_files(dir / "right", "");
    }
    for (const auto& [key, path] : left) {
      const auto r = right.find(key);
      if (r == right.end()) {
        *error = "replay: " + path + " has no right image (expected right_" + key + ".png or right/" + key + ".png)";
        return false;
      }
      first_.push_back(path);
      second_.push_back(r->second);
    }
    for (const auto& [key, path] : right) {
      if (left.count(key) == 0) {
        *error = "replay: " + path + " has no left image";
        return false;
      }
    }
    info_.kind = FrameKind::kStereoPair;
  }
  if (first_.empty()) {
    *error = "replay: no frames in " + spec_.dir +
             " (expected left_<key>.png + right_<key>.png, left/ + right/ folders of PNGs, or disparity_<key>.png)";
    return false;
  }
  info_.calibration_file.clear();
  for (const char* name : {"calibration.yaml", "calibration.yml"}) {
    if (fs::is_regular_file(dir / name, ec)) {
      info_.calibration_file = (dir / name).string();
      break;
    }
  }
  return true;
}

bool ReplayCamera::check_headers(std::string* error) {
  std::size_t max_file = 0;
  PngHeader first{};
  bool have_first = false;
  auto check = [&](const std::string& path) {
    std::uint8_t head[kPngHeaderBytes];
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    struct stat st {};
    const bool ok = fd >= 0 && ::fstat(fd, &st) == 0 && ::read(fd, head, sizeof head) == static_cast<ssize_t>(sizeof head);
    if (fd >= 0) ::close(fd);
    if (!ok) {
      *error = "replay: cannot read " + path;
      return false;
    }
    PngHeader h;
    if (const char* e = read_png_header(head, sizeof head, &h)) {
      *error = "replay: " + path + ": " + e;
      return false;
    }
    const bool colour = h.channels() >= 3;
    if (!have_first) {
      first = h;
      have_first = true;
    } else if (h.width != first.width || h.height != first.height) {
      *error = "replay: " + path + " is " + std::to_string(h.width) + "x" + std::to_string(h.height) + ", " +
               first_[0] + " is " + std::to_string(first.width) + "x" + std::to_string(first.height);
      return false;
    } else if (colour != (first.channels() >= 3) || h.bit_depth != first.bit_depth) {
      *error = "replay: " + path + " differs in colour type or depth from " + first_[0];
      return false;
    }
    if (info_.kind == FrameKind::kDisparity && (h.bit_depth != 16 || h.color_type != 0)) {
      *error = "replay: " + path + ": a disparity file must be a 16-bit gray PNG";
      return false;
    }
    if (info_.kind != FrameKind::kDisparity && h.bit_depth != 8) {
      *error = "replay: " + path + ": stereo images must be 8-bit PNGs";
      return false;
    }
    max_file = std::max(max_file, static_cast<std::size_t>(st.st_size));
    return true;
  };
  for (const auto& p : first_) if (!check(p)) return false;
  for (const auto& p : second_) if (!check(p)) return false;
  info_.width = first.width;
  info_.height = first.height;
  info_.format = info_.kind == FrameKind::kDisparity ? PixelFormat::kDisparity16
                 : first.channels() >= 3            ? PixelFormat::kBgr8
                                                    : PixelFormat::kMono8;
  // Room for every file that was there at open(); a file that grows later is reported incomplete.
  impl_->file.reset(new std::uint8_t[max_file]);
  impl_->file_capacity = max_file;
  const std::size_t max_raw =
      static_cast<std::size_t>(first.height) * (1 + static_cast<std::size_t>(first.width) * 4 * 2);
  if (!impl_->decoder.init(max_raw)) {
    *error = "replay: zlib initialisation failed";
    return false;
  }
  return true;
}

bool ReplayCamera::open(std::string* error) {
  std::string scratch;
  if (!error) error = &scratch;
  opened_ = false;
  info_ = CameraInfo{};
  if (!index(error) || !check_headers(error)) return false;
  info_.rectified = spec_.rectified;
  info_.disparity_scale = spec_.disparity_scale;
  info_.nominal_fps = options_.replay_fps;
  info_.description = "replay " + spec_.dir + " (" + std::to_string(first_.size()) +
                      (info_.kind == FrameKind::kDisparity ? " disparity images)" : " pairs)");
  opened_ = true;
  return true;
}

bool ReplayCamera::start(std::string* error) {
  if (!opened_) {
    if (error) *error = "replay: start() before a successful open()";
    return false;
  }
  started_ = true;
  next_ = 0;
  sequence_ = 0;
  start_ns_ = clock_->now_ns();
  return true;
}

const char* ReplayCamera::load(const std::string& path, const ImageView& out) {
  if (out.data == nullptr || out.width != info_.width || out.height != info_.height || out.format != info_.format ||
      out.stride < static_cast<std::size_t>(info_.width) * bytes_per_pixel(info_.format)) {
    return "frame buffers do not match info()";
  }
  const long n = read_file(path.c_str(), impl_->file.get(), impl_->file_capacity);
  if (n < 0) return "file unreadable or larger than at open()";
  return impl_->decoder.decode(impl_->file.get(), static_cast<std::size_t>(n), out);
}

FrameStatus ReplayCamera::grab(StereoFrame& frame, std::int64_t timeout_ns) {
  const std::int64_t now = clock_->now_ns();
  const std::int64_t give_up = now + std::max<std::int64_t>(timeout_ns, 0);
  if (!started_ || (next_ >= first_.size() && !options_.replay_loop)) {
    waiter_->wait_until_ns(give_up);
    ++counters_.frames_timeout;
    return FrameStatus::kTimeout;
  }
  std::int64_t stamp = now;
  if (options_.replay_fps > 0.0) {
    const std::int64_t due =
        start_ns_ + static_cast<std::int64_t>(static_cast<double>(sequence_) * 1e9 / options_.replay_fps);
    if (due > give_up) {
      waiter_->wait_until_ns(give_up);
      ++counters_.frames_timeout;
      return FrameStatus::kTimeout;
    }
    if (due > now) waiter_->wait_until_ns(due);
    stamp = due;
  }
  const std::size_t i = next_ % first_.size();
  ++next_;
  const std::uint64_t seq = sequence_++;
  const char* e = nullptr;
  if (info_.kind == FrameKind::kDisparity) {
    e = load(first_[i], frame.disparity);
  } else {
    e = load(first_[i], frame.left);
    if (!e) e = load(second_[i], frame.right);
  }
  if (e) {
    last_error_ = e;
    ++counters_.frames_incomplete;
    return FrameStatus::kIncomplete;
  }
  frame.timestamp_ns = stamp;
  frame.sequence = seq;
  ++counters_.frames_ok;
  return FrameStatus::kOk;
}

std::unique_ptr<StereoCamera> make_replay_camera(const std::string& spec, const CameraOptions& options,
                                                 std::string* error) {
  ReplaySpec r;
  if (!parse_replay_spec(spec, &r, error)) return nullptr;
  return std::make_unique<ReplayCamera>(std::move(r), options);
}

}  // namespace stereonav::hal::replay
