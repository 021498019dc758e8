// Calibration import (calibration_import.h): ROS camera_info pairs and ZED factory files.
#include "stereonav/stereo/calibration_import.h"

#include <opencv2/calib3d.hpp>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "stereonav/io/yaml_subset.h"

namespace stereonav::stereo {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& why) {
  throw CalibrationError(source + ": " + key + ": " + why);
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CalibrationError(path + ": cannot read");
  std::ostringstream t;
  t << in.rdbuf();
  return t.str();
}

// Hand-formatted camera_info files break a flow list over lines ("data: [1, 0, 0,\n 0, 1, ...]"):
// joined back into one line, which is what the YAML subset reads.
std::string join_flow_lists(const std::string& text) {
  std::string out;
  int depth = 0;
  for (char c : text) {
    if (c == '[') ++depth;
    if (c == ']' && depth > 0) --depth;
    out += (c == '\n' && depth > 0) ? ' ' : c;
  }
  return out;
}

// A camera_info matrix: {rows, cols, data: [...]} with rows * cols entries.
std::vector<double> matrix(const io::yaml::Node& root, const char* key, int rows, int cols, const std::string& source) {
  const io::yaml::Node* m = root.find(key);
  if (m == nullptr) fail(source, key, "missing");
  try {
    if (m->at("rows").as_int() != rows || m->at("cols").as_int() != cols) {
      fail(source, key, "must be " + std::to_string(rows) + "x" + std::to_string(cols));
    }
    std::vector<double> d = m->at("data").as_doubles();
    if (d.size() != static_cast<std::size_t>(rows * cols)) {
      fail(source, key, "data has " + std::to_string(d.size()) + " values, not " + std::to_string(rows * cols));
    }
    return d;
  } catch (const io::yaml::YamlError& e) {
    throw CalibrationError(source + ": " + key + ": " + e.what());
  }
}

struct RosCamera {
  int width = 0, height = 0;
  std::array<double, 9> K{}, Rrect{};
  std::vector<double> D;
  std::array<double, 12> P{};
};

RosCamera read_ros_camera(const std::string& path) {
  io::yaml::Node root;
  try {
    root = io::yaml::parse(join_flow_lists(read_all(path)), path);
  } catch (const io::yaml::YamlError& e) {
    throw CalibrationError(e.what());
  }
  RosCamera c;
  try {
    c.width = root.at("image_width").as_int();
    c.height = root.at("image_height").as_int();
  } catch (const io::yaml::YamlError& e) {
    throw CalibrationError(e.what());
  }
  const std::vector<double> k = matrix(root, "camera_matrix", 3, 3, path);
  const std::vector<double> r = matrix(root, "rectification_matrix", 3, 3, path);
  const std::vector<double> p = matrix(root, "projection_matrix", 3, 4, path);
  std::copy(k.begin(), k.end(), c.K.begin());
  std::copy(r.begin(), r.end(), c.Rrect.begin());
  std::copy(p.begin(), p.end(), c.P.begin());
  const io::yaml::Node* model = root.find("distortion_model");
  const std::string m = model != nullptr ? model->text() : "plumb_bob";
  if (m != "plumb_bob" && m != "rational_polynomial") {
    fail(path, "distortion_model", "'" + m + "' is not supported (plumb_bob or rational_polynomial; equidistant is a fisheye model)");
  }
  const io::yaml::Node* d = root.find("distortion_coefficients");
  if (d == nullptr) fail(path, "distortion_coefficients", "missing");
  try {
    c.D = d->at("data").as_doubles();
  } catch (const io::yaml::YamlError& e) {
    throw CalibrationError(path + ": distortion_coefficients: " + e.what());
  }
  if (!(c.P[0] > 0.0) || !(c.P[5] > 0.0)) fail(path, "projection_matrix", "focal lengths must be positive");
  return c;
}

// a^T b for row-major 3x3.
std::array<double, 9> at_b(const std::array<double, 9>& a, const std::array<double, 9>& b) {
  std::array<double, 9> out{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) out[i * 3 + j] += a[k * 3 + i] * b[k * 3 + j];
  return out;
}

}  // namespace

StereoCalibration import_ros(const std::string& left_path, const std::string& right_path) {
  const RosCamera l = read_ros_camera(left_path), r = read_ros_camera(right_path);
  if (l.width != r.width || l.height != r.height) {
    fail(right_path, "image_width", "the two cameras' image sizes differ");
  }
  if (l.P[3] != 0.0 || l.P[7] != 0.0) fail(left_path, "projection_matrix", "the left camera's Tx, Ty must be 0 (is this the right camera's file?)");
  if (r.P[3] == 0.0 && r.P[7] == 0.0) fail(right_path, "projection_matrix", "Tx and Ty are 0: no baseline (is this the left camera's file?)");
  StereoCalibration c;
  c.image_width = l.width;
  c.image_height = l.height;
  c.K1 = l.K;
  c.D1 = l.D;
  c.K2 = r.K;
  c.D2 = r.D;
  // Both rectified frames are parallel: R2 R = R1, and R2 T = (Tx / fx', Ty / fy', 0).
  c.R = at_b(r.Rrect, l.Rrect);
  const double t_rect[3] = {r.P[3] / r.P[0], r.P[7] / r.P[5], 0.0};
  for (int i = 0; i < 3; ++i) c.T[i] = r.Rrect[0 * 3 + i] * t_rect[0] + r.Rrect[1 * 3 + i] * t_rect[1];
  validate(c, left_path + " + " + right_path);
  return c;
}

StereoCalibration import_zed(const std::string& conf_path, const std::string& resolution) {
  static const std::map<std::string, std::array<int, 2>> kSizes = {
      {"2K", {2208, 1242}}, {"FHD", {1920, 1080}}, {"HD", {1280, 720}}, {"VGA", {672, 376}}};
  const auto size = kSizes.find(resolution);
  if (size == kSizes.end()) fail(conf_path, "--resolution", "'" + resolution + "' is not one of 2K, FHD, HD, VGA");
  // INI: [section] then key=value lines; keys compared case-insensitively (Baseline / BaseLine).
  std::map<std::string, std::map<std::string, std::string>> ini;
  std::istringstream lines(read_all(conf_path));
  std::string section;
  auto lower = [](std::string s) {
    for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return s;
  };
  auto trim = [](std::string s) {
    const std::size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  for (std::string line; std::getline(lines, line);) {
    line = trim(line);
    if (line.empty() || line[0] == '#' || line[0] == ';') continue;
    if (line.front() == '[' && line.back() == ']') {
      section = line.substr(1, line.size() - 2);
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    ini[section][lower(trim(line.substr(0, eq)))] = trim(line.substr(eq + 1));
  }
  auto number = [&](const std::string& sec, const std::string& key, const double* fallback) {
    const auto s = ini.find(sec);
    if (s != ini.end()) {
      const auto v = s->second.find(lower(key));
      if (v != s->second.end()) {
        char* end = nullptr;
        const double x = std::strtod(v->second.c_str(), &end);
        if (end == v->second.c_str() || *end != '\0' || !std::isfinite(x)) fail(conf_path, "[" + sec + "] " + key, "not a number: '" + v->second + "'");
        return x;
      }
    }
    if (fallback != nullptr) return *fallback;
    fail(conf_path, "[" + sec + "] " + key, "missing");
  };
  const double zero = 0.0;
  StereoCalibration c;
  c.image_width = size->second[0];
  c.image_height = size->second[1];
  auto camera = [&](const std::string& sec, std::array<double, 9>* K, std::vector<double>* D) {
    *K = {number(sec, "fx", nullptr), 0.0, number(sec, "cx", nullptr), 0.0, number(sec, "fy", nullptr),
          number(sec, "cy", nullptr), 0.0, 0.0, 1.0};
    *D = {number(sec, "k1", &zero), number(sec, "k2", &zero), number(sec, "p1", &zero), number(sec, "p2", &zero),
          number(sec, "k3", &zero)};
  };
  camera("LEFT_CAM_" + resolution, &c.K1, &c.D1);
  camera("RIGHT_CAM_" + resolution, &c.K2, &c.D2);
  const double baseline_mm = number("STEREO", "Baseline", nullptr);
  const double ty_default = number("STEREO", "TY", &zero), tz_default = number("STEREO", "TZ", &zero);
  const double ty_mm = number("STEREO", "TY_" + resolution, &ty_default);
  const double tz_mm = number("STEREO", "TZ_" + resolution, &tz_default);
  // The right camera sits +Baseline along x of the left: in OpenCV's x_right = R x_left + T, T.x < 0.
  c.T = {-baseline_mm * 1e-3, ty_mm * 1e-3, tz_mm * 1e-3};
  const cv::Vec3d rvec(number("STEREO", "RX_" + resolution, &zero), number("STEREO", "CV_" + resolution, &zero),
                       number("STEREO", "RZ_" + resolution, &zero));
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  for (int i = 0; i < 9; ++i) c.R[i] = R.val[i];
  validate(c, conf_path);
  return c;
}

}  // namespace stereonav::stereo
