// `stereonav calibration import` end to end: a ZED factory file in, a calibration out that
// `check-config` accepts for a board; usage and input errors.
#include <gtest/gtest.h>

#include <string>

#include "cli_harness.h"

namespace stereonav::test {
namespace {

constexpr const char* kZedConf =
    "[LEFT_CAM_HD]\nfx=700\nfy=700\ncx=640\ncy=360\nk1=-0.17\nk2=0.026\np1=0\np2=0\nk3=0\n"
    "[RIGHT_CAM_HD]\nfx=700\nfy=700\ncx=641\ncy=359\nk1=-0.17\nk2=0.026\np1=0\np2=0\nk3=0\n"
    "[STEREO]\nBaseline=120\nTY=0\nTZ=0\nCV_HD=0.001\nRX_HD=0\nRZ_HD=0\n";

class CalibrationImport : public StereonavRun {};

TEST_F(CalibrationImport, AZedFileBecomesTheBoardsCalibration) {
  write_file(path("SN7.conf"), kZedConf);
  const RunResult r = stereonav({"calibration", "import", "--zed", path("SN7.conf"), "--resolution", "HD", "--out", path("stereo.yaml")});
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_CONTAINS(r.out, "1280x720 per eye, fx 700.00 px, baseline 0.1200 m");
  write_file(path("board.yaml"), "name: r\ncamera:\n  uri: gige:Cam\n  calibration: stereo.yaml\ngpio:\n  estop: none\n");
  const RunResult c = stereonav({"check-config", "--board", path("board.yaml")});
  EXPECT_EQ(c.exit_code, 0) << c;
}

// The two files OpenCV's stereo_calib sample writes (intrinsics.yml: M1 D1 M2 D2; extrinsics.yml:
// R T R1 R2 P1 P2 Q); they carry no image size, so --width/--height give it.
TEST_F(CalibrationImport, OpenCvsStereoCalibPairWithTheImageSizeGiven) {
  auto mat = [](int rows, int cols, const std::string& data) {
    return "!!opencv-matrix\n   rows: " + std::to_string(rows) + "\n   cols: " + std::to_string(cols) + "\n   dt: d\n   data: [ " + data + " ]\n";
  };
  const std::string k = mat(3, 3, "640., 0., 320., 0., 640., 240., 0., 0., 1.");
  const std::string d = mat(1, 5, "0., 0., 0., 0., 0.");
  write_file(path("intrinsics.yml"), "%YAML:1.0\nM1: " + k + "D1: " + d + "M2: " + k + "D2: " + d);
  write_file(path("extrinsics.yml"), "%YAML:1.0\nR: " + mat(3, 3, "1., 0., 0., 0., 1., 0., 0., 0., 1.") + "T: " + mat(3, 1, "-0.06, 0., 0."));
  const RunResult r = stereonav({"calibration", "import", "--opencv", path("intrinsics.yml"), path("extrinsics.yml"),
                                 "--width", "640", "--height", "480", "--out", path("stereo.yaml")});
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_CONTAINS(r.out, "640x480 per eye, fx 640.00 px, baseline 0.0600 m");
  const RunResult no_size = stereonav({"calibration", "import", "--opencv", path("intrinsics.yml"), path("extrinsics.yml"),
                                       "--out", path("s2.yaml")});
  EXPECT_EQ(no_size.exit_code, 1) << no_size;
  EXPECT_CONTAINS(no_size.err, "image_width");
}

TEST_F(CalibrationImport, RefusedInputWritesNothing) {
  write_file(path("SN8.conf"), "[LEFT_CAM_HD]\nfx=700\n");
  const RunResult r = stereonav({"calibration", "import", "--zed", path("SN8.conf"), "--resolution", "HD", "--out", path("x.yaml")});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "[LEFT_CAM_HD] cx: missing");
  EXPECT_CONTAINS(r.err, "nothing was written");
  EXPECT_FALSE(std::filesystem::exists(path("x.yaml")));
}

TEST_F(CalibrationImport, UsageErrorsSayWhat) {
  EXPECT_EQ(stereonav({"calibration", "export"}).exit_code, 2);
  const RunResult a = stereonav({"calibration", "import", "--zed", path("a.conf"), "--out", path("x.yaml")});
  EXPECT_EQ(a.exit_code, 2) << a;
  EXPECT_CONTAINS(a.err, "--zed needs --resolution");
  const RunResult b = stereonav({"calibration", "import", "--ros", path("l.yaml"), "--out", path("x.yaml")});
  EXPECT_EQ(b.exit_code, 2) << b;  // --ros takes two files
  const RunResult c = stereonav({"calibration", "import", "--ros", "l.yaml", "r.yaml", "--zed", "z.conf"});
  EXPECT_EQ(c.exit_code, 2) << c;
}

}  // namespace
}  // namespace stereonav::test
