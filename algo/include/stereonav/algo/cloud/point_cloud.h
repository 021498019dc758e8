// Point clouds as structure-of-arrays (x[], y[], z[] in metres): the layout PCD's binary_compressed
// uses on disk, that SIMD scoring wants, and that a GPU copy wants. Capacity fixed at init.
#pragma once

#include <cstddef>
#include <cstdint>

#include "stereonav/algo/fixed/fixed_vector.h"

namespace stereonav::cloud {

// A read-only view of a cloud owned elsewhere; valid only for the duration of a call.
struct CloudView {
  const float* x = nullptr;  // metres
  const float* y = nullptr;  // metres
  const float* z = nullptr;  // metres
  std::size_t size = 0;      // points
  std::uint32_t width = 0;   // organized: columns; unorganized: == size
  std::uint32_t height = 1;  // organized: rows; unorganized: 1
  bool organized() const { return height > 1; }
};

class PointCloud {
 public:
  PointCloud() = default;
  // Allocates room for `capacity` points. Init-time only.
  explicit PointCloud(std::size_t capacity) : x_(capacity), y_(capacity), z_(capacity) {}
  void reserve_at_init(std::size_t capacity) {
    x_.reserve_at_init(capacity);
    y_.reserve_at_init(capacity);
    z_.reserve_at_init(capacity);
    width_ = 0;
    height_ = 1;
  }

  CountedStatus push_back(float x, float y, float z) {
    if (x_.full()) {
      ++overflow_;
      return Status::kCapacityExceeded;
    }
    x_.push_back(x);
    y_.push_back(y);
    z_.push_back(z);
    width_ = static_cast<std::uint32_t>(x_.size());
    height_ = 1;
    return Status::kOk;
  }

  // Sets size (and organized shape) for bulk writes through x()/y()/z(); fails beyond capacity.
  CountedStatus resize(std::size_t n, std::uint32_t width = 0, std::uint32_t height = 1) {
    if (n > capacity()) {
      ++overflow_;
      return Status::kCapacityExceeded;
    }
    x_.resize(n);
    y_.resize(n);
    z_.resize(n);
    height_ = height == 0 ? 1 : height;
    width_ = width == 0 ? static_cast<std::uint32_t>(n) : width;
    return Status::kOk;
  }

  void clear() { resize(0); }
  std::size_t size() const { return x_.size(); }
  std::size_t capacity() const { return x_.capacity(); }
  bool empty() const { return x_.empty(); }
  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }
  std::uint64_t overflow() const { return overflow_; }
  void reset_overflow() { overflow_ = 0; }

  float* x() { return x_.data(); }
  float* y() { return y_.data(); }
  float* z() { return z_.data(); }
  const float* x() const { return x_.data(); }
  const float* y() const { return y_.data(); }
  const float* z() const { return z_.data(); }

  CloudView view() const { return CloudView{x_.data(), y_.data(), z_.data(), x_.size(), width_, height_}; }

 private:
  FixedVector<float> x_, y_, z_;
  std::uint32_t width_ = 0;
  std::uint32_t height_ = 1;
  std::uint64_t overflow_ = 0;
};

}  // namespace stereonav::cloud
