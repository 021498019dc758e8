// Calibration files in OpenCV FileStorage YAML (the single-file form `stereonav calibrate` writes,
// and the intrinsics.yml + extrinsics.yml pair of OpenCV's stereo_calib sample). Every refusal
// names the file and the key, so a user can fix the file without reading this code.
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "stereonav/stereo/calibration.h"

namespace stereonav::stereo {
namespace {

// Baselines above this are almost surely millimetres written where metres were expected (a 60 mm
// rig saved in mm reads as 60 m). Real stereo rigs on a robot are centimetres to a metre or two.
constexpr double kMaxPlausibleBaselineM = 5.0;

// Checked before OpenCV's FileStorage sees a file: it recurses once per nesting level (50 000
// levels overflow the stack) and reads any size. A calibration file is ~2 KiB and 3 levels deep
// (the top map, an opencv-matrix map, its data sequence).
constexpr std::uintmax_t kMaxCalibrationBytes = std::uintmax_t{1} << 20;
constexpr int kMaxCalibrationDepth = 16;

// Line of the first place where an XML file nests elements deeper than kMaxCalibrationDepth, or 0.
int xml_too_deep_line(std::string_view t) {
  int depth = 0, line = 1;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == '\n') ++line;
    if (t[i] != '<' || i + 1 >= t.size()) continue;
    const char next = t[i + 1];
    std::size_t end = t.find(next == '!' && t.compare(i, 4, "<!--") == 0 ? "-->" : ">", i);
    if (end == std::string_view::npos) end = t.size() - 1;
    if (next == '/') {
      --depth;
    } else if (next != '?' && next != '!' && t[end - 1] != '/') {
      if (++depth > kMaxCalibrationDepth) return line;
    }
    for (std::size_t k = i; k < end; ++k) line += t[k] == '\n' ? 1 : 0;
    i = end;
  }
  return 0;
}

// Line of a tag or comment still open at the end of an XML file, or 0. OpenCV 4.6's XML parser
// reads past the end of such a file: `<?xml n=` dereferences null (found by tests/fuzz/calibration_fuzz).
int xml_open_at_end_line(std::string_view t) {
  int line = 1;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == '\n') ++line;
    if (t[i] != '<') continue;
    const std::size_t end = t.find(t.compare(i, 4, "<!--") == 0 ? "-->" : ">", i);
    if (end == std::string_view::npos) return line;
    for (std::size_t k = i; k < end; ++k) line += t[k] == '\n' ? 1 : 0;
    i = end;
  }
  return 0;
}

// The same for YAML or JSON, an upper bound of the depth at each line: open block levels (by
// indentation), the "- " entries that open further sequences on one line, and flow brackets.
int yaml_too_deep_line(std::string_view t) {
  std::vector<std::size_t> indents;  // open block levels
  int flow = 0, line = 0;
  for (std::size_t pos = 0; pos <= t.size();) {
    std::size_t nl = t.find('\n', pos);
    if (nl == std::string_view::npos) nl = t.size();
    const std::string_view raw = t.substr(pos, nl - pos);
    pos = nl + 1;
    ++line;
    std::size_t i = raw.find_first_not_of(' ');
    if (i == std::string_view::npos || raw[i] == '#' || raw[i] == '%') continue;
    int depth = 0;
    if (flow == 0) {
      while (!indents.empty() && indents.back() >= i) indents.pop_back();
      if (indents.size() >= static_cast<std::size_t>(kMaxCalibrationDepth)) return line;
      indents.push_back(i);
      int dashes = 0;
      while (i < raw.size() && raw[i] == '-' && (i + 1 == raw.size() || raw[i + 1] == ' ')) {
        ++dashes;
        i = raw.find_first_not_of(' ', i + 1);
        if (i == std::string_view::npos) i = raw.size();
      }
      depth = static_cast<int>(indents.size()) + dashes;  // one more than it can be for "- x"
      if (depth > kMaxCalibrationDepth) return line;
    } else {
      depth = static_cast<int>(indents.size());
    }
    for (; i < raw.size(); ++i) {
      const char c = raw[i];
      if (c == '"' || c == '\'') {
        for (++i; i < raw.size() && raw[i] != c; ++i) i += (c == '"' && raw[i] == '\\') ? 1 : 0;
      } else if (c == '#' && (i == 0 || raw[i - 1] == ' ')) {
        break;
      } else if (c == '[' || c == '{') {
        ++flow;
      } else if ((c == ']' || c == '}') && flow > 0) {
        --flow;
      }
      if (depth + flow > kMaxCalibrationDepth) return line;
    }
  }
  return 0;
}

// Line where a YAML file stops being one block map from column 1 (what cv::FileStorage writes), or
// 0. OpenCV 4.6's YAML parser can loop forever on text after the end of its first document, e.g.
// "---M:.\n-{]-" (found by tests/fuzz/calibration_fuzz): a root that starts indented, after "---"
// on its line, or a second "---" / "..." marker gets there.
int yaml_not_one_map_line(std::string_view t) {
  bool content = false;
  int line = 0;
  for (std::size_t pos = 0; pos <= t.size();) {
    std::size_t nl = t.find('\n', pos);
    if (nl == std::string_view::npos) nl = t.size();
    const std::string_view raw = t.substr(pos, nl - pos);
    pos = nl + 1;
    ++line;
    const std::size_t i = raw.find_first_not_of(" \t\r");
    if (i == std::string_view::npos || raw[i] == '#') continue;
    const bool marker = raw.compare(0, 3, "---") == 0 || raw.compare(0, 3, "...") == 0;
    if (!content) {
      const std::size_t rest = marker ? raw.find_first_not_of(" \t\r", 3) : 0;
      if (raw[0] == '%' || (raw.compare(0, 3, "---") == 0 && (rest == std::string_view::npos || raw[rest] == '#'))) continue;
      const unsigned char c = static_cast<unsigned char>(raw[0]);
      if (!(std::isalnum(c) || c == '_' || c == '"' || c == '\'')) return line;
      content = true;
    } else if (marker) {
      return line;
    }
  }
  return 0;
}

// Refuses a file too large or too deeply nested for FileStorage, naming the file and the line.
void check_before_opencv(const std::string& path) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxCalibrationBytes) {
    throw CalibrationError(path + ": " + std::to_string(size) + " bytes is too large for a calibration file (limit " +
                           std::to_string(kMaxCalibrationBytes) + ")");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CalibrationError(path + ": cannot open calibration file (" + std::strerror(errno) + ")");
  std::string text(static_cast<std::size_t>(kMaxCalibrationBytes) + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxCalibrationBytes) {
    throw CalibrationError(path + ": more than " + std::to_string(kMaxCalibrationBytes) +
                           " bytes is too large for a calibration file");
  }
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  const bool xml = first != std::string::npos && text[first] == '<';
  if (const int open = xml ? xml_open_at_end_line(text) : 0) {
    throw CalibrationError(path + ": a tag opened on line " + std::to_string(open) + " is not closed before the end of the file");
  }
  const int line = xml ? xml_too_deep_line(text) : yaml_too_deep_line(text);
  if (line > 0) {
    throw CalibrationError(path + ": nesting deeper than " + std::to_string(kMaxCalibrationDepth) + " levels (line " +
                           std::to_string(line) + "); a calibration file has 3");
  }
  const bool json = first != std::string::npos && text[first] == '{';
  if (const int bad = xml || json ? 0 : yaml_not_one_map_line(text)) {
    throw CalibrationError(path + ": line " + std::to_string(bad) +
                           ": a YAML calibration file is one map of keys starting in the first column");
  }
}

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& why) {
  throw CalibrationError(source + ": " + key + ": " + why);
}

std::string shape(const cv::Mat& m) { return std::to_string(m.rows) + "x" + std::to_string(m.cols); }

class CalibFile {
 public:
  explicit CalibFile(const std::string& path) : path_(path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      throw CalibrationError(path + ": cannot open calibration file (no such file)");
    }
    check_before_opencv(path);
    try {
      if (!fs_.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_AUTO)) {
        throw CalibrationError(path + ": cannot open calibration file");
      }
    } catch (const cv::Exception& e) {
      throw CalibrationError(path + ": not an OpenCV FileStorage YAML/XML file (" + e.msg + ")");
    } catch (const std::exception& e) {
      // OpenCV 4.6's parser lets standard exceptions through too: an empty key ("   : 3") throws
      // std::length_error (found by tests/fuzz/calibration_fuzz).
      throw CalibrationError(path + ": not an OpenCV FileStorage YAML/XML file (" + e.what() + ")");
    }
    if (!fs_.root().isMap()) throw CalibrationError(path + ": expected a map of keys at the top level");
  }

  const std::string& path() const { return path_; }
  bool has(const char* key) const { return !fs_[key].empty() && !fs_[key].isNone(); }

  // A whole number (image sizes). `required` false returns `fallback` when the key is absent.
  int integer(const char* key, bool required = true, int fallback = 0) const {
    const cv::FileNode n = fs_[key];
    if (n.empty() || n.isNone()) {
      if (!required) return fallback;
      fail(path_, key, "missing key");
    }
    if (!n.isInt() && !n.isReal()) fail(path_, key, "must be a number");
    const double v = n.real();
    if (!std::isfinite(v) || v != std::floor(v) || std::fabs(v) > 1e9) fail(path_, key, "must be a whole number");
    return static_cast<int>(v);
  }

  double real(const char* key, double fallback) const {
    const cv::FileNode n = fs_[key];
    if (n.empty() || n.isNone()) return fallback;
    if (!n.isInt() && !n.isReal()) fail(path_, key, "must be a number");
    const double v = n.real();
    if (!std::isfinite(v)) fail(path_, key, "must be finite");
    return v;
  }

  // A matrix as cv::FileStorage writes it (`!!opencv-matrix` with rows, cols, dt, data) or a plain
  // sequence of numbers (returned as one row). Always CV_64F, every element finite.
  cv::Mat matrix(const char* key) const {
    const cv::FileNode n = fs_[key];
    if (n.empty() || n.isNone()) fail(path_, key, "missing key");
    cv::Mat m;
    if (n.isSeq()) {
      std::vector<double> values;
      for (const cv::FileNode& item : n) {
        if (!item.isInt() && !item.isReal()) fail(path_, key, "sequence holds a non-number");
        values.push_back(item.real());
      }
      if (values.empty()) fail(path_, key, "is an empty sequence");
      m = cv::Mat(values, true).reshape(1, 1);
    } else if (n.isMap()) {
      if (n["rows"].empty() || n["cols"].empty() || n["data"].empty()) {
        fail(path_, key, "is not an opencv-matrix (needs rows, cols, dt, data)");
      }
      // OpenCV converts the data to dt on reading, saturating: fx 1000 as 'u' (8-bit) reads 255.
      if (n["dt"].isString()) {
        const std::string dt = n["dt"].string();
        if (dt == "u" || dt == "c" || dt == "w" || dt == "s" || dt == "i") {
          fail(path_, key, "matrix type dt '" + dt + "' is an integer type; calibration matrices must be 'd' or 'f'");
        }
        if (dt != "d" && dt != "f") fail(path_, key, "matrix type dt '" + dt + "' is not supported; use 'd' or 'f'");
      }
      // OpenCV allocates rows x cols (or `sizes`) before it compares them with the data: a file of a
      // few hundred bytes could ask for gigabytes (found by tests/fuzz/calibration_fuzz).
      const cv::FileNode rows = n["rows"], cols = n["cols"];
      if (!n["sizes"].empty() || !rows.isInt() || !cols.isInt() || static_cast<int>(rows) < 1 ||
          static_cast<int>(cols) < 1 ||
          static_cast<double>(static_cast<int>(rows)) * static_cast<int>(cols) != static_cast<double>(n["data"].size())) {
        fail(path_, key, "malformed opencv-matrix (rows x cols must be the number of data values)");
      }
      try {
        n >> m;
      } catch (const cv::Exception& e) {
        fail(path_, key, "malformed opencv-matrix (" + e.msg + ")");
      }
      if (m.empty()) fail(path_, key, "malformed opencv-matrix (empty)");
      if (m.channels() != 1) fail(path_, key, "must have one channel");
    } else {
      fail(path_, key, "must be a matrix, not a single value");
    }
    m.convertTo(m, CV_64F);
    for (int r = 0; r < m.rows; ++r) {
      for (int c = 0; c < m.cols; ++c) {
        if (!std::isfinite(m.at<double>(r, c))) fail(path_, key, "has a non-finite element");
      }
    }
    return m;
  }

  std::array<double, 9> mat3x3(const char* key) const {
    const cv::Mat m = matrix(key);
    if (m.rows != 3 || m.cols != 3) fail(path_, key, "must be 3x3, is " + shape(m));
    std::array<double, 9> out{};
    for (int i = 0; i < 9; ++i) out[static_cast<std::size_t>(i)] = m.at<double>(i / 3, i % 3);
    return out;
  }

  std::vector<double> vector_of(const char* key) const {
    const cv::Mat m = matrix(key);
    if (m.rows != 1 && m.cols != 1) fail(path_, key, "must be a row or column vector, is " + shape(m));
    std::vector<double> out(m.begin<double>(), m.end<double>());
    return out;
  }

  // R as a 3x3 matrix, or as a 3-element Rodrigues vector (what cv::stereoRectify also accepts).
  std::array<double, 9> rotation(const char* key) const {
    const cv::Mat m = matrix(key);
    if (m.total() == 3 && (m.rows == 1 || m.cols == 1)) {
      cv::Mat r;
      cv::Rodrigues(m.reshape(1, 3), r);
      std::array<double, 9> out{};
      for (int i = 0; i < 9; ++i) out[static_cast<std::size_t>(i)] = r.at<double>(i / 3, i % 3);
      return out;
    }
    if (m.rows != 3 || m.cols != 3) fail(path_, key, "must be 3x3 (or a 3-element rotation vector), is " + shape(m));
    return mat3x3(key);
  }

  std::array<double, 3> vec3(const char* key) const {
    const std::vector<double> v = vector_of(key);
    if (v.size() != 3) fail(path_, key, "must have 3 elements, has " + std::to_string(v.size()));
    return {v[0], v[1], v[2]};
  }

  // An optional matrix that we do not use (stereo_calib's R1 R2 P1 P2 Q) but refuse when malformed,
  // since a file with a broken one was not written by the tool it claims to come from.
  void optional_shape(const char* key, int rows, int cols) const {
    if (!has(key)) return;
    const cv::Mat m = matrix(key);
    if (m.rows != rows || m.cols != cols) {
      fail(path_, key, "must be " + std::to_string(rows) + "x" + std::to_string(cols) + ", is " + shape(m));
    }
  }

 private:
  std::string path_;
  cv::FileStorage fs_;
};

void check_distortion_length(const CalibFile& f, const char* key, const std::vector<double>& d) {
  const std::size_t n = d.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    fail(f.path(), key, "must have 4, 5, 8, 12 or 14 coefficients, has " + std::to_string(n));
  }
}

void read_extrinsics(const CalibFile& f, StereoCalibration& c) {
  c.R = f.rotation("R");
  c.T = f.vec3("T");
  if (c.baseline_m() > kMaxPlausibleBaselineM) {
    fail(f.path(), "T", "baseline " + std::to_string(c.baseline_m()) +
                            " m looks like millimetres or board squares; T must be in metres "
                            "(calibrate with the square size in metres)");
  }
}

}  // namespace

StereoCalibration load_calibration(const std::string& path) {
  const CalibFile f(path);
  StereoCalibration c;
  c.image_width = f.integer("image_width");
  c.image_height = f.integer("image_height");
  c.K1 = f.mat3x3("K1");
  c.D1 = f.vector_of("D1");
  check_distortion_length(f, "D1", c.D1);
  c.K2 = f.mat3x3("K2");
  c.D2 = f.vector_of("D2");
  check_distortion_length(f, "D2", c.D2);
  read_extrinsics(f, c);
  c.rms_reprojection_px = f.real("rms_reprojection_px", -1.0);
  c.epipolar_error_px = f.real("epipolar_error_px", -1.0);
  validate(c, path);
  return c;
}

StereoCalibration load_calibration_pair(const std::string& intrinsics_path, const std::string& extrinsics_path,
                                        int fallback_width, int fallback_height) {
  const CalibFile in(intrinsics_path);
  StereoCalibration c;
  c.image_width = in.integer("image_width", false, fallback_width);
  c.image_height = in.integer("image_height", false, fallback_height);
  if (c.image_width <= 0 || c.image_height <= 0) {
    fail(intrinsics_path, c.image_width <= 0 ? "image_width" : "image_height",
         "missing key and no image size given (stereo_calib does not write one: pass the camera's size)");
  }
  c.K1 = in.mat3x3("M1");
  c.D1 = in.vector_of("D1");
  check_distortion_length(in, "D1", c.D1);
  c.K2 = in.mat3x3("M2");
  c.D2 = in.vector_of("D2");
  check_distortion_length(in, "D2", c.D2);
  // validate() names K1/K2; in this form the keys are M1/M2, so check them under their own names.
  StereoCalibration only_intrinsics = c;
  only_intrinsics.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  only_intrinsics.T = {1, 0, 0};
  try {
    validate(only_intrinsics, intrinsics_path);
  } catch (const CalibrationError& e) {
    std::string msg = e.what();
    const std::string k1 = intrinsics_path + ": K1:";
    const std::string k2 = intrinsics_path + ": K2:";
    if (msg.rfind(k1, 0) == 0) msg = intrinsics_path + ": M1:" + msg.substr(k1.size());
    if (msg.rfind(k2, 0) == 0) msg = intrinsics_path + ": M2:" + msg.substr(k2.size());
    throw CalibrationError(msg);
  }

  const CalibFile ex(extrinsics_path);
  read_extrinsics(ex, c);
  ex.optional_shape("R1", 3, 3);
  ex.optional_shape("R2", 3, 3);
  ex.optional_shape("P1", 3, 4);
  ex.optional_shape("P2", 3, 4);
  ex.optional_shape("Q", 4, 4);
  validate(c, extrinsics_path);
  return c;
}

void save_calibration(const StereoCalibration& calib, const std::string& path) {
  validate(calib, path);
  auto mat = [](const double* v, int rows, int cols) {
    return cv::Mat(rows, cols, CV_64F, const_cast<double*>(v)).clone();
  };
  {
    // Probe first: OpenCV logs its own complaint to stderr when it cannot open a file for writing.
    std::ofstream probe(path, std::ios::trunc);
    if (!probe) throw CalibrationError(path + ": cannot write calibration file (" + std::strerror(errno) + ")");
  }
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw CalibrationError(path + ": cannot write calibration file");
    fs.writeComment("stereonav stereo calibration: OpenCV stereoCalibrate convention, x_right = R * x_left + T, T in metres");
    fs << "image_width" << calib.image_width;
    fs << "image_height" << calib.image_height;
    fs << "K1" << mat(calib.K1.data(), 3, 3);
    fs << "D1" << mat(calib.D1.data(), 1, static_cast<int>(calib.D1.size()));
    fs << "K2" << mat(calib.K2.data(), 3, 3);
    fs << "D2" << mat(calib.D2.data(), 1, static_cast<int>(calib.D2.size()));
    fs << "R" << mat(calib.R.data(), 3, 3);
    fs << "T" << mat(calib.T.data(), 3, 1);
    if (calib.rms_reprojection_px >= 0.0) fs << "rms_reprojection_px" << calib.rms_reprojection_px;
    if (calib.epipolar_error_px >= 0.0) fs << "epipolar_error_px" << calib.epipolar_error_px;
    fs.release();
  } catch (const cv::Exception& e) {
    throw CalibrationError(path + ": cannot write calibration file (" + e.msg + ")");
  }
}

}  // namespace stereonav::stereo
