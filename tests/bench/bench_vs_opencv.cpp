// The distance transform beside OpenCV's exact one (cv::distanceTransform, DIST_L2 with
// DIST_MASK_PRECISE: Felzenszwalb-Huttenlocher) on the same maps, in one process.
//   stereonav centre metric, uncapped  vs  OpenCV: the same problem (distance between cell centres)
//   stereonav square metric, capped    : what the costmap actually runs
// Prints medians and the ratio, and checks the two centre-metric results agree.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "stereonav/algo/plan/distance_transform.h"
#include "stereonav/io/ros_map.h"
#include "stereonav/sim/synthetic_floorplan.h"

namespace {

using namespace stereonav;
using Clock = std::chrono::steady_clock;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "bench_vs_opencv: ours %s failed\n", what);
  std::exit(1);
}

template <typename F>
double median_ms(int repeat, F f) {
  std::vector<double> t;
  for (int r = 0; r < repeat; ++r) {
    const auto a = Clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

void compare(const char* name, const map::StateGrid& g, int repeat) {
  const map::GridGeometry& geo = g.geometry();
  std::vector<std::uint8_t> blocked(geo.cell_count());
  cv::Mat src(geo.height, geo.width, CV_8U);  // OpenCV: distance to the nearest zero pixel
  for (int j = 0; j < geo.height; ++j) {
    for (int i = 0; i < geo.width; ++i) {
      const bool b = g.at(i, j) != map::CellState::kFree;
      blocked[geo.index(i, j)] = b ? 1 : 0;
      src.at<std::uint8_t>(j, i) = b ? 0 : 255;
    }
  }
  plan::DistanceTransform dt(geo.width, geo.height);
  map::Grid<float> ours(geo);
  cv::Mat theirs;
  const double t_ours = median_ms(repeat, [&] {
    if (dt.squared(blocked.data(), geo, plan::DistanceTo::kCellCentres, false, &ours) != Status::kOk) fail("distance transform");
    for (std::size_t k = 0; k < ours.size(); ++k) ours[k] = std::sqrt(ours[k]);
  });
  const double t_cv = median_ms(repeat, [&] { cv::distanceTransform(src, theirs, cv::DIST_L2, cv::DIST_MASK_PRECISE); });
  double worst = 0.0;
  for (int j = 0; j < geo.height; ++j) {
    for (int i = 0; i < geo.width; ++i) {
      worst = std::max(worst, static_cast<double>(std::fabs(ours.at(i, j) - theirs.at<float>(j, i))));
    }
  }
  const double t_sq = median_ms(repeat, [&] {
    if (dt.squared(blocked.data(), geo, plan::DistanceTo::kCellSquares, true, &ours, 1.35f / geo.resolution_m) != Status::kOk) {
      fail("distance transform (squares)");
    }
  });
  std::printf("%-28s %5dx%-5d  EDT centre metric: stereonav %7.3f ms, OpenCV %7.3f ms, ratio %.2fx "
              "(max |diff| %.2g cells); square metric capped (costmap): %7.3f ms\n",
              name, geo.width, geo.height, t_ours, t_cv, t_cv / t_ours, worst, t_sq);
}

}  // namespace

int main(int argc, char** argv) {
  const int repeat = argc > 1 ? std::max(1, std::atoi(argv[1])) : 21;
  cv::setNumThreads(1);  // one core, like ours
  try {
    map::StateGrid nav2;
    io::load_ros_map(std::string(STEREONAV_SHARED_DATA) + "/maps/tb3_sandbox.yaml", &nav2);
    compare("nav2 tb3_sandbox", nav2, repeat);
  } catch (const std::exception& e) {
    std::printf("nav2 map skipped: %s\n", e.what());
  }
  for (const auto& [w, h] : {std::pair{400, 400}, std::pair{1000, 1700}, std::pair{2000, 2000}}) {
    sim::FloorplanConfig c;
    c.width = w;
    c.height = h;
    map::StateGrid g;
    sim::render_floorplan(c, &g);
    compare("synthetic floor plan", g, repeat);
  }
  return 0;
}
