// `stereonav calibrate`: stereo calibration from chessboard image pairs with OpenCV calib3d
// (findChessboardCorners + cornerSubPix, calibrateCamera per side, then stereoCalibrate), written
// in the calibration file form that `stereonav stereo` reads (docs/calibration.md).
#include <glob.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "out/json_writer.h"
#include "stereonav/stereo/calibration.h"

namespace stereonav::app {
namespace {

constexpr const char* kHelp =
    "usage: stereonav calibrate --left 'GLOB' --right 'GLOB' --board COLSxROWS --square M --out FILE\n"
    "         [--min-pairs N] [--k3] [--json]\n"
    "  --left/--right: shell patterns (quote them) of the left and right images; pairs are matched\n"
    "      by sorted file name, so both must match the same number of files.\n"
    "  --board COLSxROWS: INNER corners of the chessboard per row and per column (a board of 10x7\n"
    "      squares has 9x6 inner corners). Prefer one even and one odd count: a square board's\n"
    "      orientation is ambiguous.\n"
    "  --square M: side of one square in metres (sets the unit of T: metres).\n"
    "  --min-pairs N: fail when fewer pairs show the whole board in both images (default 5).\n"
    "  --k3: also estimate the radial coefficient k3 (fixed at 0 by default; needs many views).\n"
    "  Pairs where the board is not found in either image are skipped and listed on stderr.\n";

struct BoardSize {
  int cols = 0;
  int rows = 0;
};

BoardSize parse_board(const std::string& s) {
  const std::size_t x = s.find_first_of("xX");
  auto whole = [&](const std::string& part) {
    if (part.empty() || part.size() > 4 || part.find_first_not_of("0123456789") != std::string::npos) return -1;
    return std::stoi(part);
  };
  BoardSize b;
  if (x != std::string::npos) {
    b.cols = whole(s.substr(0, x));
    b.rows = whole(s.substr(x + 1));
  }
  if (b.cols < 2 || b.rows < 2 || b.cols > 200 || b.rows > 200) {
    throw UsageError("--board must be COLSxROWS inner corners, each 2..200 (e.g. 9x6), not '" + s + "'");
  }
  return b;
}

std::vector<std::string> glob_files(const std::string& option, const std::string& pattern) {
  glob_t g{};
  const int rc = ::glob(pattern.c_str(), 0, nullptr, &g);
  std::vector<std::string> files;
  if (rc == 0) {
    for (std::size_t i = 0; i < g.gl_pathc; ++i) files.emplace_back(g.gl_pathv[i]);
  }
  globfree(&g);
  if (rc == GLOB_NOMATCH || (rc == 0 && files.empty())) {
    throw std::runtime_error("--" + option + " '" + pattern + "': no files match");
  }
  if (rc != 0) throw std::runtime_error("--" + option + " '" + pattern + "': cannot read the directory");
  std::sort(files.begin(), files.end());
  return files;
}

cv::Mat read_gray(const std::string& path) {
  cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (img.empty()) throw std::runtime_error(path + ": cannot read the image (missing or not an image OpenCV decodes)");
  return img;
}

// Corners of the board in one image, refined to sub-pixel; empty when the whole board is not seen.
std::vector<cv::Point2f> find_corners(const cv::Mat& gray, const BoardSize& board) {
  std::vector<cv::Point2f> corners;
  const bool found = cv::findChessboardCorners(gray, cv::Size(board.cols, board.rows), corners,
                                               cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  if (!found) return {};
  // The refinement window must stay inside one square: a third of the smallest corner spacing.
  double spacing = 1e9;
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c + 1 < board.cols; ++c) {
      const cv::Point2f d = corners[static_cast<std::size_t>(r * board.cols + c + 1)] -
                            corners[static_cast<std::size_t>(r * board.cols + c)];
      spacing = std::min(spacing, std::hypot(static_cast<double>(d.x), static_cast<double>(d.y)));
    }
  }
  const int half = std::clamp(static_cast<int>(spacing / 3.0), 2, 11);
  cv::cornerSubPix(gray, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  return corners;
}

std::string base_name(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

void copy_matrix(const cv::Mat& m, double* out, std::size_t n) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  for (std::size_t i = 0; i < n; ++i) out[i] = d.at<double>(static_cast<int>(i));
}

void json_array(JsonWriter& w, const char* key, const double* v, std::size_t n) {
  w.begin_array(key);
  for (std::size_t i = 0; i < n; ++i) w.value(nullptr, v[i]);
  w.end_array();
}

}  // namespace

int cmd_calibrate(int argc, char** argv) {
  const std::vector<OptionSpec> specs = {{"help", false},  {"left", true},      {"right", true},
                                         {"board", true},  {"square", true},    {"out", true},
                                         {"min-pairs", true}, {"k3", false},    {"json", false}};
  const CliArgs args(argc, argv, 2, specs);
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  for (const char* required : {"left", "right", "board", "square", "out"}) {
    if (!args.has(required)) throw UsageError(std::string("--") + required + " is required");
  }
  const BoardSize board = parse_board(*args.str("board"));
  const double square = *args.number("square", 1e-6, 10.0);
  const std::string out = *args.str("out");
  const auto min_pairs = static_cast<std::size_t>(args.integer_or("min-pairs", 5, 3, 100000));
  const bool json = args.has("json");

  const std::vector<std::string> left = glob_files("left", *args.str("left"));
  const std::vector<std::string> right = glob_files("right", *args.str("right"));
  if (left.size() != right.size()) {
    throw std::runtime_error("--left matches " + std::to_string(left.size()) + " files but --right matches " +
                             std::to_string(right.size()) +
                             ": pairs are matched by sorted file name, so the counts must be equal");
  }

  std::vector<cv::Point3f> board_points;
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.cols; ++c) {
      board_points.emplace_back(static_cast<float>(c * square), static_cast<float>(r * square), 0.0f);
    }
  }

  cv::Size size;
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> left_points;
  std::vector<std::vector<cv::Point2f>> right_points;
  std::vector<std::string> skipped;
  for (std::size_t i = 0; i < left.size(); ++i) {
    const cv::Mat l = read_gray(left[i]);
    const cv::Mat r = read_gray(right[i]);
    if (size.empty()) size = l.size();
    for (const auto* p : {&left[i], &right[i]}) {
      const cv::Size s = p == &left[i] ? l.size() : r.size();
      if (s != size) {
        throw std::runtime_error(*p + ": image is " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                                 ", the first one is " + std::to_string(size.width) + "x" +
                                 std::to_string(size.height) + ": all images must have one size");
      }
    }
    std::vector<cv::Point2f> lc = find_corners(l, board);
    std::vector<cv::Point2f> rc = lc.empty() ? std::vector<cv::Point2f>{} : find_corners(r, board);
    if (lc.empty() || rc.empty()) {
      const std::string why = base_name(left[i]) + " / " + base_name(right[i]) + ": board " + std::to_string(board.cols) +
                              "x" + std::to_string(board.rows) + " not found in the " +
                              (lc.empty() ? "left" : "right") + " image";
      std::fprintf(stderr, "stereonav calibrate: skipping pair %zu (%s)\n", i + 1, why.c_str());
      skipped.push_back(why);
      continue;
    }
    object_points.push_back(board_points);
    left_points.push_back(std::move(lc));
    right_points.push_back(std::move(rc));
  }
  const std::size_t used = object_points.size();
  if (used < min_pairs) {
    throw std::runtime_error("only " + std::to_string(used) + " of " + std::to_string(left.size()) +
                             " pairs show the whole " + std::to_string(board.cols) + "x" + std::to_string(board.rows) +
                             " board in both images; at least " + std::to_string(min_pairs) +
                             " are needed (--min-pairs)");
  }

  const int dist_flags = args.has("k3") ? 0 : cv::CALIB_FIX_K3;
  cv::Mat k1, d1, k2, d2;
  std::vector<cv::Mat> rvecs, tvecs;
  const double rms_left = cv::calibrateCamera(object_points, left_points, size, k1, d1, rvecs, tvecs, dist_flags);
  const double rms_right = cv::calibrateCamera(object_points, right_points, size, k2, d2, rvecs, tvecs, dist_flags);
  cv::Mat rot, trans, essential, fundamental;
  const double rms = cv::stereoCalibrate(
      object_points, left_points, right_points, k1, d1, k2, d2, size, rot, trans, essential, fundamental,
      cv::CALIB_USE_INTRINSIC_GUESS | dist_flags,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6));

  // Epipolar error: distance of each right point to the epipolar line of its left point, both
  // undistorted into their camera's pixel coordinates (F relates undistorted pixels).
  double epi_sum = 0.0;
  std::size_t epi_n = 0;
  for (std::size_t i = 0; i < used; ++i) {
    std::vector<cv::Point2f> lu, ru;
    cv::undistortPoints(left_points[i], lu, k1, d1, cv::noArray(), k1);
    cv::undistortPoints(right_points[i], ru, k2, d2, cv::noArray(), k2);
    std::vector<cv::Vec3f> lines;
    cv::computeCorrespondEpilines(lu, 1, fundamental, lines);
    for (std::size_t j = 0; j < ru.size(); ++j) {
      epi_sum += std::fabs(static_cast<double>(lines[j][0] * ru[j].x + lines[j][1] * ru[j].y + lines[j][2]));
      ++epi_n;
    }
  }
  const double epipolar = epi_n > 0 ? epi_sum / static_cast<double>(epi_n) : 0.0;

  stereo::StereoCalibration calib;
  calib.image_width = size.width;
  calib.image_height = size.height;
  copy_matrix(k1, calib.K1.data(), 9);
  copy_matrix(k2, calib.K2.data(), 9);
  calib.D1.resize(d1.total());
  calib.D2.resize(d2.total());
  copy_matrix(d1, calib.D1.data(), calib.D1.size());
  copy_matrix(d2, calib.D2.data(), calib.D2.size());
  copy_matrix(rot, calib.R.data(), 9);
  copy_matrix(trans, calib.T.data(), 3);
  calib.rms_reprojection_px = rms;
  calib.epipolar_error_px = epipolar;
  stereo::save_calibration(calib, out);  // validates: a degenerate result is refused, not written

  if (!json) {
    std::printf("%zu of %zu pairs used (%zu skipped), %dx%d images\n", used, left.size(), skipped.size(), size.width,
                size.height);
    std::printf("RMS reprojection error: %.4f px (stereo), %.4f px left, %.4f px right; epipolar error %.4f px\n",
                rms, rms_left, rms_right, epipolar);
    std::printf("left  fx %.3f fy %.3f cx %.3f cy %.3f\n", calib.K1[0], calib.K1[4], calib.K1[2], calib.K1[5]);
    std::printf("right fx %.3f fy %.3f cx %.3f cy %.3f\n", calib.K2[0], calib.K2[4], calib.K2[2], calib.K2[5]);
    std::printf("baseline %.6f m, T = (%.6f, %.6f, %.6f) m; written to %s\n", calib.baseline_m(), calib.T[0],
                calib.T[1], calib.T[2], out.c_str());
    return 0;
  }
  JsonWriter w;
  w.begin_object();
  w.value("pairs", static_cast<std::uint64_t>(left.size()));
  w.value("pairs_used", static_cast<std::uint64_t>(used));
  w.begin_array("skipped");
  for (const std::string& s : skipped) w.value(nullptr, s);
  w.end_array();
  w.value("image_width", static_cast<std::int64_t>(size.width));
  w.value("image_height", static_cast<std::int64_t>(size.height));
  w.value("rms_reprojection_px", rms);
  w.value("rms_left_px", rms_left);
  w.value("rms_right_px", rms_right);
  w.value("epipolar_error_px", epipolar);
  w.value("baseline_m", calib.baseline_m());
  json_array(w, "K1", calib.K1.data(), 9);
  json_array(w, "D1", calib.D1.data(), calib.D1.size());
  json_array(w, "K2", calib.K2.data(), 9);
  json_array(w, "D2", calib.D2.data(), calib.D2.size());
  json_array(w, "R", calib.R.data(), 9);
  json_array(w, "T", calib.T.data(), 3);
  w.value("out", out);
  w.end_object();
  std::printf("%s\n", w.str().c_str());
  return 0;
}

}  // namespace stereonav::app

STEREONAV_COMMAND("calibrate", "stereo calibration from chessboard image pairs (OpenCV calib3d)", stereonav::app::cmd_calibrate)
