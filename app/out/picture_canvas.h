// A small RGB raster for the PNG pictures (plan.png, run.png): pixels, disks, lines, circles.
// Tools-side only (allocates), never in the loop.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace stereonav::app {

struct Rgb {
  std::uint8_t r, g, b;
};

class Canvas {
 public:
  Canvas(int w, int h) : w_(w), h_(h), px_(static_cast<std::size_t>(w) * h * 3, 255) {}
  void set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
    std::uint8_t* p = &px_[(static_cast<std::size_t>(y) * w_ + x) * 3];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  void disk(double cx, double cy, double r, Rgb c) {
    const int x0 = static_cast<int>(std::floor(cx - r)), x1 = static_cast<int>(std::ceil(cx + r));
    const int y0 = static_cast<int>(std::floor(cy - r)), y1 = static_cast<int>(std::ceil(cy + r));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        if (std::hypot(x + 0.5 - cx, y + 0.5 - cy) <= r + 0.5) set(x, y, c);
      }
    }
  }
  void line(double x0, double y0, double x1, double y1, Rgb c, double thick) {
    const double len = std::hypot(x1 - x0, y1 - y0);
    const int n = 1 + static_cast<int>(len * 2.0);
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      disk(x0 + t * (x1 - x0), y0 + t * (y1 - y0), 0.5 * thick, c);
    }
  }
  void circle(double cx, double cy, double r, Rgb c) {
    const int n = 16 + static_cast<int>(r * 8.0);
    for (int k = 0; k < n; ++k) {
      const double a0 = 2.0 * M_PI * k / n, a1 = 2.0 * M_PI * (k + 1) / n;
      line(cx + r * std::cos(a0), cy + r * std::sin(a0), cx + r * std::cos(a1), cy + r * std::sin(a1), c, 1);
    }
  }
  const std::uint8_t* data() const { return px_.data(); }

 private:
  int w_, h_;
  std::vector<std::uint8_t> px_;
};


}  // namespace stereonav::app
