// Tests for calibration files: save -> load round trip, files written by hand in both forms
// (single file; OpenCV stereo_calib's intrinsics.yml + extrinsics.yml), and every refusal naming
// the file and the key.
#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "in_child.h"
#include "stereonav/stereo/calibration.h"

namespace {

namespace fs = std::filesystem;
using stereonav::stereo::CalibrationError;
using stereonav::stereo::load_calibration;
using stereonav::stereo::load_calibration_pair;
using stereonav::stereo::save_calibration;
using stereonav::stereo::StereoCalibration;

StereoCalibration sample() {
  StereoCalibration c;
  c.image_width = 1280;
  c.image_height = 720;
  c.K1 = {700.25, 0.0, 640.5, 0.0, 701.125, 360.75, 0.0, 0.0, 1.0};
  c.D1 = {-0.1, 0.01, 0.001, -0.002, 0.0003};
  c.K2 = {698.0, 0.0, 630.0, 0.0, 699.0, 355.0, 0.0, 0.0, 1.0};
  c.D2 = {-0.09, 0.02, 0.0, 0.0};
  const double a = 0.01;  // a small rotation about y
  c.R = {std::cos(a), 0.0, std::sin(a), 0.0, 1.0, 0.0, -std::sin(a), 0.0, std::cos(a)};
  c.T = {-0.12, 0.001, 0.002};
  return c;
}

// Matrices in the text form cv::FileStorage writes.
std::string matrix(const std::string& key, int rows, int cols, const std::string& data) {
  return key + ": !!opencv-matrix\n   rows: " + std::to_string(rows) + "\n   cols: " + std::to_string(cols) +
         "\n   dt: d\n   data: [ " + data + " ]\n";
}

const char* kK1 = "700., 0., 640., 0., 700., 360., 0., 0., 1.";
const char* kK2 = "702., 0., 636., 0., 702., 362., 0., 0., 1.";
const char* kD = "-0.1, 0.01, 0., 0., 0.";
const char* kI = "1., 0., 0., 0., 1., 0., 0., 0., 1.";
const char* kT = "-0.06, 0., 0.";

struct Fields {
  std::string width = "image_width: 1280\n";
  std::string height = "image_height: 720\n";
  std::string k1 = matrix("K1", 3, 3, kK1);
  std::string d1 = matrix("D1", 1, 5, kD);
  std::string k2 = matrix("K2", 3, 3, kK2);
  std::string d2 = matrix("D2", 1, 5, kD);
  std::string r = matrix("R", 3, 3, kI);
  std::string t = matrix("T", 3, 1, kT);
  std::string text() const { return "%YAML:1.0\n---\n" + width + height + k1 + d1 + k2 + d2 + r + t; }
};

class CalibrationIo : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "stereonav_calib_io_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr) << std::strerror(errno);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = (fs::path(dir_) / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  // Loads `text` and returns the error message; fails the test when it loads.
  std::string error_of(const std::string& text) {
    const std::string p = write("bad.yml", text);
    try {
      load_calibration(p);
    } catch (const CalibrationError& e) {
      return e.what();
    }
    ADD_FAILURE() << "loaded without error:\n" << text;
    return "";
  }
  std::string dir_;
};

#define EXPECT_CONTAINS(text, fragment) \
  EXPECT_NE(std::string(text).find(fragment), std::string::npos) << "'" << (text) << "' lacks '" << (fragment) << "'"

TEST_F(CalibrationIo, SaveThenLoadIsExact) {
  const StereoCalibration c = [] {
    StereoCalibration s = sample();
    s.rms_reprojection_px = 0.21;
    s.epipolar_error_px = 0.13;
    return s;
  }();
  const std::string p = (fs::path(dir_) / "calib.yml").string();
  save_calibration(c, p);
  const StereoCalibration back = load_calibration(p);
  EXPECT_EQ(back.image_width, c.image_width);
  EXPECT_EQ(back.image_height, c.image_height);
  EXPECT_EQ(back.K1, c.K1);
  EXPECT_EQ(back.K2, c.K2);
  EXPECT_EQ(back.D1, c.D1);
  EXPECT_EQ(back.D2, c.D2);
  EXPECT_EQ(back.R, c.R);
  EXPECT_EQ(back.T, c.T);
  EXPECT_EQ(back.rms_reprojection_px, 0.21);
  EXPECT_EQ(back.epipolar_error_px, 0.13);
  // The file is the documented form: OpenCV's header and opencv-matrix entries with our key names.
  std::ifstream in(p);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.rfind("%YAML:1.0", 0), 0u) << text;
  for (const char* key : {"image_width:", "image_height:", "K1: !!opencv-matrix", "D1: !!opencv-matrix",
                          "K2: !!opencv-matrix", "D2: !!opencv-matrix", "R: !!opencv-matrix", "T: !!opencv-matrix"}) {
    EXPECT_CONTAINS(text, key);
  }
}

TEST_F(CalibrationIo, QualityFiguresAreOptional) {
  const std::string p = (fs::path(dir_) / "calib.yml").string();
  save_calibration(sample(), p);
  const StereoCalibration back = load_calibration(p);
  EXPECT_LT(back.rms_reprojection_px, 0.0);
  EXPECT_LT(back.epipolar_error_px, 0.0);
}

TEST_F(CalibrationIo, ReadsHandWrittenFileWithPlainSequencesAndFloatData) {
  Fields f;
  f.d1 = "D1: [ -0.1, 0.01, 0, 0 ]\n";           // a plain YAML sequence
  f.t = matrix("T", 1, 3, kT);                     // a row vector is accepted too
  f.k1 = "K1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: f\n   data: [ " + std::string(kK1) + " ]\n";
  const StereoCalibration c = load_calibration(write("c.yml", f.text()));
  EXPECT_EQ(c.D1.size(), 4u);
  EXPECT_DOUBLE_EQ(c.K1[0], 700.0);
  EXPECT_DOUBLE_EQ(c.K1[2], 640.0);
  EXPECT_DOUBLE_EQ(c.K2[5], 362.0);
  EXPECT_DOUBLE_EQ(c.baseline_m(), 0.06);
}

TEST_F(CalibrationIo, RotationVectorIsConverted) {
  Fields f;
  f.r = matrix("R", 3, 1, "0., 0.1, 0.");
  const StereoCalibration c = load_calibration(write("c.yml", f.text()));
  EXPECT_NEAR(c.R[0], std::cos(0.1), 1e-12);
  EXPECT_NEAR(c.R[2], std::sin(0.1), 1e-12);
  EXPECT_NEAR(c.R[6], -std::sin(0.1), 1e-12);
}

TEST_F(CalibrationIo, MissingKeysAreNamed) {
  const Fields good;
  const std::pair<const char*, std::string Fields::*> fields[] = {
      {"image_width", &Fields::width}, {"image_height", &Fields::height}, {"K1", &Fields::k1},
      {"D1", &Fields::d1},             {"K2", &Fields::k2},               {"D2", &Fields::d2},
      {"R", &Fields::r},               {"T", &Fields::t}};
  for (const auto& [key, member] : fields) {
    Fields f = good;
    f.*member = "";
    const std::string msg = error_of(f.text());
    EXPECT_CONTAINS(msg, std::string(key) + ": missing key");
    EXPECT_CONTAINS(msg, "bad.yml");
  }
}

TEST_F(CalibrationIo, WrongShapesAreNamed) {
  {
    Fields f;
    f.k1 = matrix("K1", 2, 3, "1, 0, 0, 0, 1, 0");
    EXPECT_CONTAINS(error_of(f.text()), "K1: must be 3x3, is 2x3");
  }
  {
    Fields f;
    f.k2 = matrix("K2", 1, 3, "1, 0, 0");
    EXPECT_CONTAINS(error_of(f.text()), "K2: must be 3x3, is 1x3");
  }
  {
    Fields f;
    f.d2 = matrix("D2", 1, 6, "0, 0, 0, 0, 0, 0");
    EXPECT_CONTAINS(error_of(f.text()), "D2: must have 4, 5, 8, 12 or 14 coefficients, has 6");
  }
  {
    Fields f;
    f.d1 = matrix("D1", 2, 4, "0, 0, 0, 0, 0, 0, 0, 0");
    EXPECT_CONTAINS(error_of(f.text()), "D1: must be a row or column vector, is 2x4");
  }
  {
    Fields f;
    f.r = matrix("R", 2, 2, "1, 0, 0, 1");
    EXPECT_CONTAINS(error_of(f.text()), "R: must be 3x3");
  }
  {
    Fields f;
    f.t = matrix("T", 4, 1, "1, 0, 0, 0");
    EXPECT_CONTAINS(error_of(f.text()), "T: must have 3 elements, has 4");
  }
  {
    Fields f;
    f.k1 = "K1: 700\n";
    EXPECT_CONTAINS(error_of(f.text()), "K1: must be a matrix");
  }
  {
    Fields f;
    f.k1 = "K1: !!opencv-matrix\n   rows: 3\n   dt: d\n   data: [ 1 ]\n";
    EXPECT_CONTAINS(error_of(f.text()), "K1: is not an opencv-matrix");
  }
  {
    Fields f;
    f.width = "image_width: 1280.5\n";
    EXPECT_CONTAINS(error_of(f.text()), "image_width: must be a whole number");
  }
  {
    Fields f;
    f.height = "image_height: tall\n";
    EXPECT_CONTAINS(error_of(f.text()), "image_height: must be a number");
  }
}

TEST_F(CalibrationIo, NonFiniteValuesAreNamed) {
  {
    Fields f;
    f.k2 = matrix("K2", 3, 3, "700., 0., .Nan, 0., 700., 360., 0., 0., 1.");
    EXPECT_CONTAINS(error_of(f.text()), "K2: has a non-finite element");
  }
  {
    Fields f;
    f.d1 = matrix("D1", 1, 4, ".Inf, 0., 0., 0.");
    EXPECT_CONTAINS(error_of(f.text()), "D1: has a non-finite element");
  }
  {
    Fields f;
    f.t = matrix("T", 3, 1, "-.Inf, 0., 0.");
    EXPECT_CONTAINS(error_of(f.text()), "T: has a non-finite element");
  }
}

TEST_F(CalibrationIo, InconsistentValuesAreNamed) {
  {
    Fields f;
    f.r = matrix("R", 3, 3, "1., 0., 0., 0., 1., 0., 0., 0.5, 1.");
    EXPECT_CONTAINS(error_of(f.text()), "R: is not orthonormal");
  }
  {
    Fields f;
    f.r = matrix("R", 3, 3, "-1., 0., 0., 0., 1., 0., 0., 0., 1.");  // a reflection
    EXPECT_CONTAINS(error_of(f.text()), "R: has determinant");
  }
  {
    Fields f;
    f.t = matrix("T", 3, 1, "0., 0., 0.");
    EXPECT_CONTAINS(error_of(f.text()), "T: baseline is zero");
  }
  {
    Fields f;
    f.t = matrix("T", 3, 1, "-60., 0., 0.");  // millimetres
    EXPECT_CONTAINS(error_of(f.text()), "T: baseline 60");
    EXPECT_CONTAINS(error_of(f.text()), "millimetres");
  }
  {
    Fields f;
    f.k1 = matrix("K1", 3, 3, "700., 0., 2000., 0., 700., 360., 0., 0., 1.");
    EXPECT_CONTAINS(error_of(f.text()), "K1: principal point lies outside the image");
  }
  {
    Fields f;
    f.k2 = matrix("K2", 3, 3, "-700., 0., 640., 0., 700., 360., 0., 0., 1.");
    EXPECT_CONTAINS(error_of(f.text()), "K2: focal lengths");
  }
  {
    Fields f;
    f.width = "image_width: 0\n";
    EXPECT_CONTAINS(error_of(f.text()), "image_width: must be a positive");
  }
}

TEST_F(CalibrationIo, UnreadableFilesAreNamed) {
  try {
    load_calibration((fs::path(dir_) / "absent.yml").string());
    ADD_FAILURE() << "loaded a missing file";
  } catch (const CalibrationError& e) {
    EXPECT_CONTAINS(e.what(), "absent.yml: cannot open");
  }
  const std::string msg = error_of("%YAML:1.0\n---\nK1: [ 1, 2\n  : : {\n");
  EXPECT_CONTAINS(msg, "bad.yml");
}

TEST_F(CalibrationIo, SaveRefusesAnInvalidCalibration) {
  StereoCalibration c = sample();
  c.T = {0.0, 0.0, 0.0};
  EXPECT_THROW(save_calibration(c, (fs::path(dir_) / "x.yml").string()), CalibrationError);
  EXPECT_THROW(save_calibration(sample(), (fs::path(dir_) / "no_dir" / "x.yml").string()), CalibrationError);
}

// ---- OpenCV's stereo_calib sample: intrinsics.yml (M1 D1 M2 D2) + extrinsics.yml (R T R1 R2 P1 P2 Q)

std::string intrinsics_text(const std::string& extra = "") {
  return "%YAML:1.0\n---\n" + extra + matrix("M1", 3, 3, kK1) + matrix("D1", 1, 5, kD) + matrix("M2", 3, 3, kK2) +
         matrix("D2", 1, 5, kD);
}

std::string extrinsics_text(const std::string& q = matrix("Q", 4, 4, "1,0,0,-640, 0,1,0,-360, 0,0,0,700, 0,0,16.6,0")) {
  return "%YAML:1.0\n---\n" + matrix("R", 3, 3, kI) + matrix("T", 3, 1, kT) + matrix("R1", 3, 3, kI) +
         matrix("R2", 3, 3, kI) + matrix("P1", 3, 4, "700,0,640,0, 0,700,360,0, 0,0,1,0") +
         matrix("P2", 3, 4, "700,0,640,-42, 0,700,360,0, 0,0,1,0") + q;
}

TEST_F(CalibrationIo, StereoCalibSamplePair) {
  const std::string in = write("intrinsics.yml", intrinsics_text());
  const std::string ex = write("extrinsics.yml", extrinsics_text());
  const StereoCalibration c = load_calibration_pair(in, ex, 1280, 720);
  EXPECT_EQ(c.image_width, 1280);
  EXPECT_EQ(c.image_height, 720);
  EXPECT_DOUBLE_EQ(c.K1[0], 700.0);
  EXPECT_DOUBLE_EQ(c.K2[2], 636.0);
  EXPECT_EQ(c.D2.size(), 5u);
  EXPECT_DOUBLE_EQ(c.baseline_m(), 0.06);
}

TEST_F(CalibrationIo, StereoCalibPairSizeFromTheFileWins) {
  const std::string in = write("intrinsics.yml", intrinsics_text("image_width: 1280\nimage_height: 800\n"));
  const std::string ex = write("extrinsics.yml", extrinsics_text());
  const StereoCalibration c = load_calibration_pair(in, ex);
  EXPECT_EQ(c.image_width, 1280);
  EXPECT_EQ(c.image_height, 800);
}

TEST_F(CalibrationIo, StereoCalibPairErrorsNameFileAndKey) {
  const std::string in = write("intrinsics.yml", intrinsics_text());
  const std::string ex = write("extrinsics.yml", extrinsics_text());
  auto error_of_pair = [](const std::string& i, const std::string& e, int w, int h) -> std::string {
    try {
      load_calibration_pair(i, e, w, h);
    } catch (const CalibrationError& err) {
      return err.what();
    }
    ADD_FAILURE() << "loaded without error";
    return "";
  };
  EXPECT_CONTAINS(error_of_pair(in, ex, 0, 0), "intrinsics.yml: image_width: missing key and no image size given");
  // Principal point (640, 360) outside a 320x240 image: reported under the file's key M1.
  EXPECT_CONTAINS(error_of_pair(in, ex, 320, 240), "intrinsics.yml: M1: principal point lies outside");
  const std::string bad_q = write("bad_q.yml", extrinsics_text(matrix("Q", 3, 3, kI)));
  EXPECT_CONTAINS(error_of_pair(in, bad_q, 1280, 720), "bad_q.yml: Q: must be 4x4, is 3x3");
  const std::string no_m2 = write("no_m2.yml", "%YAML:1.0\n---\n" + matrix("M1", 3, 3, kK1) + matrix("D1", 1, 5, kD));
  EXPECT_CONTAINS(error_of_pair(no_m2, ex, 1280, 720), "no_m2.yml: M2: missing key");
  const std::string no_t = write("no_t.yml", "%YAML:1.0\n---\n" + matrix("R", 3, 3, kI));
  EXPECT_CONTAINS(error_of_pair(in, no_t, 1280, 720), "no_t.yml: T: missing key");
  // Millimetres where metres are expected (baseline above 5 m) are refused.
  const std::string mm = write("mm.yml", "%YAML:1.0\n---\n" + matrix("R", 3, 3, kI) + matrix("T", 3, 1, "-60, 0, 0"));
  EXPECT_CONTAINS(error_of_pair(in, mm, 1280, 720), "mm.yml: T: baseline 60");
}

// ---- limits checked before OpenCV sees the file, and integer matrix types --------------------

// load_calibration(path) in a child process: "ok", the CalibrationError message, or "crashed"
// (OpenCV's FileStorage recurses per nesting level and overflows the stack on a deep file).
std::string load_in_child(const std::string& path) {
  const stereonav::test::ChildOutcome c = stereonav::test::in_child([&path] {
    std::string outcome = "ok";
    try {
      (void)load_calibration(path);
    } catch (const CalibrationError& e) {
      outcome = e.what();
    } catch (const std::exception& e) {
      outcome = std::string("other exception: ") + e.what();
    }
    return outcome;
  });
  return c.exited ? c.text : "crashed";
}

TEST_F(CalibrationIo, DeeplyNestedFilesAreRefusedBeforeOpenCvReadsThem) {
  const int kLevels = 50000;
  std::string flow = "%YAML:1.0\n---\nimage_width: 1280\nK1: ", block = flow, xml = "<?xml version=\"1.0\"?>\n<opencv_storage>\n";
  for (int i = 0; i < kLevels; ++i) flow += '[';
  for (int i = 0; i < kLevels; ++i) flow += ']';
  flow += "\n";
  block += "\n";
  for (int i = 0; i < kLevels; ++i) block += "- ";
  block += "1\n";
  for (int i = 0; i < kLevels; ++i) xml += "<a>";
  for (int i = 0; i < kLevels; ++i) xml += "</a>";
  xml += "\n</opencv_storage>\n";
  for (const auto& [name, text] : {std::pair<std::string, std::string>{"flow.yml", flow}, {"block.yml", block},
                                   {"xml.xml", xml}}) {
    const std::string p = write(name, text);
    const std::string outcome = load_in_child(p);
    EXPECT_CONTAINS(outcome, p + ": nesting deeper than 16 levels (line ");
  }
  // A file at a modest depth is not refused for it: 16 levels of flow sequences reach OpenCV,
  // which then finds K1 is no matrix.
  Fields f;
  f.k1 = "K1: " + std::string(15, '[') + "1" + std::string(15, ']') + "\n";
  EXPECT_CONTAINS(error_of(f.text()), "K1: ");
  EXPECT_EQ(error_of(f.text()).find("nesting"), std::string::npos);
}

TEST_F(CalibrationIo, OversizedFilesAreRefusedBeforeOpenCvReadsThem) {
  Fields f;
  std::string text = f.text();
  while (text.size() <= (std::size_t{1} << 20)) text += "# padding padding padding padding padding padding\n";
  const std::string p = write("big.yml", text);
  EXPECT_CONTAINS(load_in_child(p), p + ": " + std::to_string(text.size()) +
                                        " bytes is too large for a calibration file (limit 1048576)");
}

// What calibration_fuzz found in OpenCV 4.6's FileStorage (tests/fuzz/corpus/calibration_fuzz/
// regress_*): each is a CalibrationError that says why, in a child (the old code crashed, hung,
// threw std::length_error or asked for 48 GiB).
TEST_F(CalibrationIo, InputsThatBrokeOpenCvsParserAreRefusedWithAReason) {
  const std::string head = "%YAML:1.0\n---\nimage_width: 1280\nimage_height: 720\n";
  const std::string k1 = "K1: !!opencv-matrix\n   rows: 3\n";
  const std::string data = "   dt: d\n   data: [ 700., 0., 640., 0., 700., 360., 0., 0., 1. ]\n";
  EXPECT_CONTAINS(load_in_child(write("xml_open.xml", "<?xml n=")), "a tag opened on line 1 is not closed before the end");
  EXPECT_CONTAINS(load_in_child(write("second_doc.yml", "%YAML:1.\n---M:.\n-{]-\n")),
                  "second_doc.yml: line 2: a YAML calibration file is one map of keys starting in the first column");
  EXPECT_CONTAINS(load_in_child(write("empty_key.yml", head + k1 + "   : 3\n   cols: 3\n" + data)),
                  "not an OpenCV FileStorage YAML/XML file");
  EXPECT_CONTAINS(load_in_child(write("huge.yml", head + k1 + "   cols: 400000000\n" + data)),
                  "K1: malformed opencv-matrix (rows x cols must be the number of data values)");
  EXPECT_CONTAINS(load_in_child(write("sizes.yml", head + k1 + "   cols: 3\n   sizes: [ 3, 3 ]\n" + data)),
                  "K1: malformed opencv-matrix");
  // What OpenCV writes still loads: %YAML, ---, keys from column 1, comments, block sequences.
  Fields f;
  std::string good = f.text();
  good.insert(good.find("---\n") + 4, "# written by hand\n");
  EXPECT_EQ(load_in_child(write("good.yml", good)), "ok");
}

TEST_F(CalibrationIo, IntegerMatrixTypesAreRefused) {
  // An 8-bit matrix saturates fx = 1000 to 255 when OpenCV reads it; no integer type is a
  // calibration OpenCV wrote, so every one is refused with its key rather than converted.
  for (const char* dt : {"u", "c", "w", "s", "i"}) {
    Fields f;
    f.k1 = "K1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: " + std::string(dt) +
           "\n   data: [ 1000, 0, 640, 0, 1000, 360, 0, 0, 1 ]\n";
    EXPECT_CONTAINS(error_of(f.text()), std::string("K1: matrix type dt '") + dt +
                                            "' is an integer type; calibration matrices must be 'd' or 'f'");
  }
  Fields f;
  f.k1 = "K1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: f\n   data: [ 1000, 0, 640, 0, 1000, 360, 0, 0, 1 ]\n";
  EXPECT_EQ(load_calibration(write("float.yml", f.text())).K1[0], 1000.0);
}

}  // namespace
