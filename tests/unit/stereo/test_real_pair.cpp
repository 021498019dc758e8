// Smoke test on a real rectified stereo pair: PCL's stereo test images (../shared/data/pcl/
// stereo_left.pcd, stereo_right.pcd: organized 640x480 PCDs holding rgba only). The project's PCD
// reader reads x y z only, so this test unpacks the rgba field itself (binary_compressed: LZF of
// the fields stored one after another; with rgba as the only field, 4 bytes per point).
// The pair's calibration is not published with it: an assumed pinhole (f = 500 px, B = 0.1 m,
// no distortion, R = I) runs the whole pipeline; the test checks that it runs, matches a good
// share of the pixels with both matchers, and that the two matchers agree where both match.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "ideal_calibration.h"
#include "shared_data.h"
#include "stereonav/io/lzf.h"
#include "stereonav/stereo/stereo_pipeline.h"

namespace stereonav::stereo {
namespace {

struct GreyImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
};

// rgba (PCL packs it as 0xAARRGGBB in a little-endian uint32) -> grey (ITU-R BT.601 weights).
GreyImage read_rgba_pcd(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  GreyImage im;
  std::size_t pos = 0;
  std::string fields, data;
  while (pos < bytes.size()) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) break;
    std::istringstream line(bytes.substr(pos, end - pos));
    pos = end + 1;
    std::string key;
    line >> key;
    if (key == "FIELDS") line >> fields;
    if (key == "WIDTH") line >> im.width;
    if (key == "HEIGHT") line >> im.height;
    if (key == "DATA") {
      line >> data;
      break;
    }
  }
  if (fields != "rgba" || data != "binary_compressed" || im.width <= 0 || im.height <= 0) {
    ADD_FAILURE() << path << ": expected an organized rgba-only binary_compressed PCD";
    return {};
  }
  std::uint32_t compressed = 0, raw = 0;
  std::memcpy(&compressed, bytes.data() + pos, 4);
  std::memcpy(&raw, bytes.data() + pos + 4, 4);
  const std::size_t n = static_cast<std::size_t>(im.width) * im.height;
  std::vector<std::uint8_t> rgba(raw);
  if (raw != 4 * n || pos + 8 + compressed > bytes.size() ||
      io::lzf_decompress(reinterpret_cast<const std::uint8_t*>(bytes.data() + pos + 8), compressed, rgba.data(),
                         rgba.size()) != raw) {
    ADD_FAILURE() << path << ": bad compressed data";
    return {};
  }
  im.pixels.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t b = rgba[4 * i], g = rgba[4 * i + 1], r = rgba[4 * i + 2];
    im.pixels[i] = static_cast<std::uint8_t>((299 * r + 587 * g + 114 * b + 500) / 1000);
  }
  return im;
}


TEST(RealStereoPair, EveryMatcherProducesAConsistentCloud) {
  const std::string dir = stereonav::test::shared_data("pcl/");
  STEREONAV_REQUIRE_SHARED_DATA(dir + "stereo_left.pcd");
  GreyImage left = read_rgba_pcd(dir + "stereo_left.pcd");
  GreyImage right = read_rgba_pcd(dir + "stereo_right.pcd");
  ASSERT_EQ(left.width, 640);
  ASSERT_EQ(left.height, 480);
  ASSERT_EQ(right.width, left.width);
  ASSERT_EQ(right.height, left.height);
  const hal::ImageView lv{left.pixels.data(), left.width, left.height, static_cast<std::size_t>(left.width),
                          hal::PixelFormat::kMono8};
  const hal::ImageView rv{right.pixels.data(), right.width, right.height, static_cast<std::size_t>(right.width),
                          hal::PixelFormat::kMono8};
  cloud::PointCloud clouds[4];
  const MatcherKind kinds[4] = {MatcherKind::kBm, MatcherKind::kSgbm3Way, MatcherKind::kFixedBm, MatcherKind::kSgm};
  for (int k = 0; k < 4; ++k) {
    StereoPipelineConfig cfg;
    cfg.matcher.kind = kinds[k];
    cfg.matcher.num_disparities = 64;
    StereoPipeline p;
    p.init(stereonav::test::ideal_calibration(left.width, left.height, 500), cfg);
    clouds[k].reserve_at_init(p.points_capacity());
    ASSERT_EQ(p.process(lv, rv, clouds[k]), Status::kOk);
    const double fraction = static_cast<double>(p.last_stats().valid_points) / clouds[k].size();
    std::printf("%s: %.3f of pixels have a point\n", to_string(kinds[k]), fraction);
    // Measured: bm 0.24, sgbm 0.47, sgm 0.43 (plain surfaces; the BM texture threshold drops them).
    const bool semi_global = kinds[k] == MatcherKind::kSgbm3Way || kinds[k] == MatcherKind::kSgm;
    EXPECT_GT(fraction, semi_global ? 0.35 : 0.15) << to_string(kinds[k]);
  }
  // Where both match, most depths agree within 5 % (measured 0.85).
  std::size_t both = 0, agree = 0;
  for (std::size_t i = 0; i < clouds[0].size(); ++i) {
    const float a = clouds[0].z()[i], b = clouds[1].z()[i];
    if (!std::isfinite(a) || !std::isfinite(b)) continue;
    ++both;
    agree += std::fabs(a - b) <= 0.05f * b;
  }
  std::printf("both matched %zu pixels, %.3f of them agree within 5%%\n", both, static_cast<double>(agree) / both);
  EXPECT_GT(static_cast<double>(agree), 0.8 * static_cast<double>(both));
  // Our block matcher against OpenCV's StereoBM (the same algorithm; no left-right check here).
  std::size_t both_bm = 0, agree_bm = 0;
  for (std::size_t i = 0; i < clouds[0].size(); ++i) {
    const float a = clouds[0].z()[i], b = clouds[2].z()[i];
    if (!std::isfinite(a) || !std::isfinite(b)) continue;
    ++both_bm;
    agree_bm += std::fabs(a - b) <= 0.05f * a;
  }
  std::printf("bm and fixed-bm both matched %zu pixels, %.3f agree within 5%%\n", both_bm,
              static_cast<double>(agree_bm) / both_bm);
  EXPECT_GT(static_cast<double>(agree_bm), 0.9 * static_cast<double>(both_bm));
  // sgm against SGBM (both semi-global; different costs and windows): where both match, most agree.
  std::size_t both_sg = 0, agree_sg = 0;
  for (std::size_t i = 0; i < clouds[1].size(); ++i) {
    const float a = clouds[1].z()[i], b = clouds[3].z()[i];
    if (!std::isfinite(a) || !std::isfinite(b)) continue;
    ++both_sg;
    agree_sg += std::fabs(a - b) <= 0.05f * a;
  }
  std::printf("sgbm and sgm both matched %zu pixels, %.3f agree within 5%%\n", both_sg,
              static_cast<double>(agree_sg) / both_sg);
  EXPECT_GT(static_cast<double>(agree_sg), 0.8 * static_cast<double>(both_sg));
}

}  // namespace
}  // namespace stereonav::stereo
