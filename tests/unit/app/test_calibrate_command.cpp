// `stereonav calibrate` end to end: chessboard views rendered here by ray casting through a known
// stereo rig (intrinsics, radial distortion, R, T) are written as PNG pairs; the command must
// recover the rig. Plus its refusals: no files, unequal counts, pairs without a board.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "cli_harness.h"
#include "stereonav/io/png.h"

namespace stereonav::test {
namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kCols = 9;  // inner corners
constexpr int kRows = 6;
constexpr double kSquare = 0.03;  // metres

using Mat3 = std::array<double, 9>;
using Vec3 = std::array<double, 3>;

struct Camera {
  double fx, fy, cx, cy, k1, k2;
};

// The rig to recover: x_right = R * x_left + T (OpenCV stereoCalibrate convention).
const Camera kLeft{520.0, 516.0, 318.0, 243.0, -0.12, 0.04};
const Camera kRight{526.0, 523.0, 326.0, 237.0, -0.10, 0.03};
const Vec3 kT{-0.10, 0.002, 0.001};

Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return c;
}
Vec3 mul(const Mat3& a, const Vec3& v) {
  return {a[0] * v[0] + a[1] * v[1] + a[2] * v[2], a[3] * v[0] + a[4] * v[1] + a[5] * v[2],
          a[6] * v[0] + a[7] * v[1] + a[8] * v[2]};
}
Mat3 rot_x(double a) { return {1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)}; }
Mat3 rot_y(double a) { return {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)}; }
Mat3 rot_z(double a) { return {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1}; }

const Mat3 kR = mul(rot_y(0.02), rot_x(-0.01));

// Board pose in a camera frame: a board point (X, Y, 0) is at rot * (X, Y, 0) + pos.
struct Pose {
  Mat3 rot;
  Vec3 pos;
};

// Grey level of the board plane at board coordinates (x, y): squares from (-sq, -sq) to
// (cols*sq, rows*sq), a white margin of one square, mid-grey beyond.
double board_level(double x, double y) {
  const double s = kSquare;
  if (x < -2 * s || x > (kCols + 1) * s || y < -2 * s || y > (kRows + 1) * s) return 110.0;
  if (x < -s || x > kCols * s || y < -s || y > kRows * s) return 235.0;
  const int ix = static_cast<int>(std::floor(x / s)) + 1;
  const int iy = static_cast<int>(std::floor(y / s)) + 1;
  return ((ix + iy) % 2 == 0) ? 25.0 : 235.0;
}

// Ray-casts every pixel (3x3 samples) through the camera's distortion onto the board plane.
std::vector<std::uint8_t> render(const Camera& c, const Pose& p) {
  std::vector<std::uint8_t> img(static_cast<std::size_t>(kWidth * kHeight));
  const Vec3 n{p.rot[2], p.rot[5], p.rot[8]};  // board normal in the camera frame
  const double n_dot_pos = n[0] * p.pos[0] + n[1] * p.pos[1] + n[2] * p.pos[2];
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      double sum = 0.0;
      for (int sv = 0; sv < 3; ++sv) {
        for (int su = 0; su < 3; ++su) {
          const double xd = (u + (su + 0.5) / 3.0 - 0.5 - c.cx) / c.fx;
          const double yd = (v + (sv + 0.5) / 3.0 - 0.5 - c.cy) / c.fy;
          double x = xd, y = yd;  // undistort: fixed-point iteration on the radial model
          for (int it = 0; it < 10; ++it) {  // converges to ~1e-8 px here
            const double r2 = x * x + y * y;
            const double f = 1.0 + c.k1 * r2 + c.k2 * r2 * r2;
            x = xd / f;
            y = yd / f;
          }
          const double s = n_dot_pos / (n[0] * x + n[1] * y + n[2]);
          const Vec3 d{s * x - p.pos[0], s * y - p.pos[1], s - p.pos[2]};
          // board coordinates: rot^T * d
          const double bx = p.rot[0] * d[0] + p.rot[3] * d[1] + p.rot[6] * d[2];
          const double by = p.rot[1] * d[0] + p.rot[4] * d[1] + p.rot[7] * d[2];
          sum += s > 0 ? board_level(bx, by) : 110.0;
        }
      }
      img[static_cast<std::size_t>(v * kWidth + u)] = static_cast<std::uint8_t>(std::lround(sum / 9.0));
    }
  }
  return img;
}

// Board poses in the left camera frame: centred at `centre`, tilted about x, y and z.
Pose board_pose(double tilt_x, double tilt_y, double roll, const Vec3& centre) {
  Pose p;
  p.rot = mul(rot_z(roll), mul(rot_y(tilt_y), rot_x(tilt_x)));
  const Vec3 half = mul(p.rot, Vec3{(kCols - 1) * kSquare / 2, (kRows - 1) * kSquare / 2, 0.0});
  p.pos = {centre[0] - half[0], centre[1] - half[1], centre[2] - half[2]};
  return p;
}

class CalibrateCommand : public StereonavRun {
 protected:
  // Writes pair i as left_NN.png / right_NN.png.
  void write_pair(int i, const Pose& left_pose) {
    const Pose right_pose{mul(kR, left_pose.rot), [&] {
                            Vec3 t = mul(kR, left_pose.pos);
                            for (int k = 0; k < 3; ++k) t[k] += kT[k];
                            return t;
                          }()};
    write_images(i, render(kLeft, left_pose), render(kRight, right_pose));
  }
  void write_images(int i, const std::vector<std::uint8_t>& l, const std::vector<std::uint8_t>& r) {
    const std::string id = (i < 10 ? "0" : "") + std::to_string(i);
    io::write_png(path("left_" + id + ".png"), kWidth, kHeight, 1, l.data());
    io::write_png(path("right_" + id + ".png"), kWidth, kHeight, 1, r.data());
  }
  // Twelve views covering the image at several distances and tilts; rendered once per process.
  void write_views() {
    struct Rendered {
      std::vector<std::uint8_t> left, right;
    };
    static const std::vector<Rendered> views = [] {
      const std::vector<Pose> poses = {
          board_pose(0.0, 0.0, 0.0, {-0.05, 0.0, 0.75}),      board_pose(0.35, 0.0, 0.05, {-0.05, -0.05, 0.8}),
          board_pose(-0.35, 0.0, -0.05, {-0.05, 0.05, 0.8}), board_pose(0.0, 0.4, 0.1, {-0.12, 0.0, 0.8}),
          board_pose(0.0, -0.4, -0.1, {0.02, 0.0, 0.8}),      board_pose(0.25, 0.3, 0.2, {-0.15, -0.08, 0.85}),
          board_pose(-0.25, -0.3, -0.2, {0.03, 0.08, 0.85}),  board_pose(0.3, -0.25, 0.0, {0.03, -0.08, 0.8}),
          board_pose(-0.3, 0.25, 0.15, {-0.15, 0.08, 0.8}),   board_pose(0.1, 0.1, 0.3, {-0.05, 0.0, 0.65}),
          board_pose(-0.1, -0.15, -0.3, {-0.05, 0.0, 0.95}),  board_pose(0.2, -0.1, 0.5, {-0.06, 0.02, 0.75}),
      };
      std::vector<Rendered> out;
      for (const Pose& lp : poses) {
        Pose rp{mul(kR, lp.rot), mul(kR, lp.pos)};
        for (int k = 0; k < 3; ++k) rp.pos[k] += kT[k];
        out.push_back({render(kLeft, lp), render(kRight, rp)});
      }
      return out;
    }();
    for (std::size_t i = 0; i < views.size(); ++i) write_images(static_cast<int>(i), views[i].left, views[i].right);
  }
  std::vector<std::string> base_args() {
    return {"calibrate", "--left",  path("left_*.png"), "--right", path("right_*.png"), "--board",
            "9x6",       "--square", "0.03",            "--out",   path("calib.yml"),    "--json"};
  }
};

std::array<double, 9> arr9(const Json& j, const std::string& key) {
  const Json& v = at(j, key);
  std::array<double, 9> out{};
  if (v.type != Json::Type::kArray || v.items.size() != 9) throw std::runtime_error(key + " is not 9 numbers");
  for (std::size_t i = 0; i < 9; ++i) out[i] = v.items[i].number;
  return out;
}

void expect_intrinsics(const std::array<double, 9>& k, const Camera& c, const char* side) {
  SCOPED_TRACE(side);
  EXPECT_NEAR(k[0], c.fx, 0.01 * c.fx);
  EXPECT_NEAR(k[4], c.fy, 0.01 * c.fy);
  EXPECT_NEAR(k[2], c.cx, 0.01 * c.cx);
  EXPECT_NEAR(k[5], c.cy, 0.01 * c.cy);
}

TEST_F(CalibrateCommand, RecoversTheRenderedRig) {
  write_views();
  const Json j = stereonav_json(base_args());
  EXPECT_EQ(u64(j, "pairs"), 12u);
  EXPECT_EQ(u64(j, "pairs_used"), 12u);
  expect_intrinsics(arr9(j, "K1"), kLeft, "left");
  expect_intrinsics(arr9(j, "K2"), kRight, "right");
  const double true_baseline = std::sqrt(kT[0] * kT[0] + kT[1] * kT[1] + kT[2] * kT[2]);
  EXPECT_NEAR(num(j, "baseline_m"), true_baseline, 0.01 * true_baseline);
  const std::array<double, 3> t = vec3(j, "T");
  EXPECT_NEAR(t[0], kT[0], 0.01 * std::fabs(kT[0]));
  const std::array<double, 9> r = arr9(j, "R");
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(r[static_cast<std::size_t>(i)], kR[static_cast<std::size_t>(i)], 2e-3) << i;
  EXPECT_LT(num(j, "rms_reprojection_px"), 0.5);
  EXPECT_LT(num(j, "epipolar_error_px"), 0.5);
  std::printf("calibrate: rms %.4f px, epipolar %.4f px, baseline %.6f m (true %.6f), fx %.3f (true %.1f)\n",
              num(j, "rms_reprojection_px"), num(j, "epipolar_error_px"), num(j, "baseline_m"), true_baseline,
              arr9(j, "K1")[0], kLeft.fx);
  // The written file is the documented single-file form.
  const std::string text = read_file(path("calib.yml"));
  EXPECT_EQ(text.rfind("%YAML:1.0", 0), 0u);
  for (const char* key : {"image_width: 640", "image_height: 480", "K1: !!opencv-matrix", "D2: !!opencv-matrix",
                          "R: !!opencv-matrix", "T: !!opencv-matrix", "rms_reprojection_px:", "epipolar_error_px:"}) {
    EXPECT_CONTAINS(text, key);
  }
  // Without --json: a readable summary.
  std::vector<std::string> args = base_args();
  args.pop_back();
  const RunResult plain = stereonav(args);
  ASSERT_EQ(plain.exit_code, 0) << plain;
  EXPECT_CONTAINS(plain.out, "12 of 12 pairs used (0 skipped), 640x480 images");
  EXPECT_CONTAINS(plain.out, "RMS reprojection error: ");
  EXPECT_CONTAINS(plain.out, "written to " + path("calib.yml"));
}

TEST_F(CalibrateCommand, PairWithoutBoardIsSkippedAndNamed) {
  write_views();
  const std::vector<std::uint8_t> blank(static_cast<std::size_t>(kWidth * kHeight), 128);
  io::write_png(path("right_05.png"), kWidth, kHeight, 1, blank.data());
  const RunResult r = stereonav(base_args());
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_CONTAINS(r.err, "skipping pair 6 (left_05.png / right_05.png: board 9x6 not found in the right image)");
  const Json j = parse_json(r.out);
  EXPECT_EQ(u64(j, "pairs_used"), 11u);
  EXPECT_EQ(at(j, "skipped").items.size(), 1u);
}

TEST_F(CalibrateCommand, TooFewPairsFail) {
  write_pair(0, board_pose(0.0, 0.0, 0.0, {-0.05, 0.0, 0.75}));
  const RunResult r = stereonav(base_args());  // --min-pairs defaults to 5
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "only 1 of 1 pairs show the whole 9x6 board in both images; at least 5 are needed");
  expect_no_json(r);
  EXPECT_FALSE(fs::exists(path("calib.yml")));
}

TEST_F(CalibrateCommand, WrongBoardSizeFindsNothing) {
  write_pair(0, board_pose(0.0, 0.0, 0.0, {-0.05, 0.0, 0.75}));
  std::vector<std::string> args = base_args();
  args[6] = "7x5";
  const RunResult r = stereonav(args);
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "board 7x5 not found in the left image");
  EXPECT_CONTAINS(r.err, "only 0 of 1 pairs");
}

TEST_F(CalibrateCommand, NoFilesMatch) {
  const RunResult r = stereonav(base_args());
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "--left '" + path("left_*.png") + "': no files match");
  expect_no_json(r);
}

TEST_F(CalibrateCommand, UnequalCounts) {
  const std::vector<std::uint8_t> blank(static_cast<std::size_t>(16 * 16), 128);
  for (const char* name : {"left_00.png", "left_01.png", "right_00.png"}) io::write_png(path(name), 16, 16, 1, blank.data());
  const RunResult r = stereonav(base_args());
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "--left matches 2 files but --right matches 1");
}

TEST_F(CalibrateCommand, BadOptions) {
  std::vector<std::string> args = base_args();
  args[6] = "9by6";
  RunResult r = stereonav(args);
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "--board must be COLSxROWS");
  r = stereonav({"calibrate", "--left", "a", "--right", "b", "--board", "9x6", "--square", "0.03"});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "--out is required");
}

}  // namespace
}  // namespace stereonav::test
