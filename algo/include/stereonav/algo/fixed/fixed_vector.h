// A vector whose capacity is fixed when it is constructed (at init) and never changes.
// push_back on a full vector returns kCapacityExceeded and bumps overflow(); it never reallocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>

#include "stereonav/algo/fixed/status.h"

namespace stereonav {

template <typename T>
class FixedVector {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>,
                "FixedVector holds plain data only (no constructors run per element)");

 public:
  static constexpr std::size_t kAlignment = 64;  // bytes: one cache line, full SIMD width

  FixedVector() = default;
  // Allocates `capacity` elements once. Call at init only.
  explicit FixedVector(std::size_t capacity) { reserve_at_init(capacity); }
  ~FixedVector() { release(); }

  FixedVector(const FixedVector&) = delete;
  FixedVector& operator=(const FixedVector&) = delete;
  FixedVector(FixedVector&& o) noexcept { swap(o); }
  FixedVector& operator=(FixedVector&& o) noexcept {
    if (this != &o) {
      release();
      swap(o);
    }
    return *this;
  }

  // Replaces the storage with `capacity` elements; contents are lost. Init-time only.
  void reserve_at_init(std::size_t capacity) {
    release();
    if (capacity > 0) {
      data_ = static_cast<T*>(::operator new(capacity * sizeof(T), std::align_val_t(kAlignment)));
    }
    capacity_ = capacity;
  }

  CountedStatus push_back(const T& v) {
    if (size_ == capacity_) {
      ++overflow_;
      return Status::kCapacityExceeded;
    }
    data_[size_++] = v;
    return Status::kOk;
  }

  // Sets the size without touching elements (new ones are uninitialised). Fails beyond capacity.
  CountedStatus resize(std::size_t n) {
    if (n > capacity_) {
      ++overflow_;
      return Status::kCapacityExceeded;
    }
    size_ = n;
    return Status::kOk;
  }

  void clear() { size_ = 0; }
  // Overflow count since the last reset_overflow(): how many elements were refused.
  std::uint64_t overflow() const { return overflow_; }
  void reset_overflow() { overflow_ = 0; }

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == capacity_; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }

 private:
  void release() {
    if (data_ != nullptr) ::operator delete(data_, std::align_val_t(kAlignment));
    data_ = nullptr;
    capacity_ = size_ = 0;
  }
  void swap(FixedVector& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    std::swap(capacity_, o.capacity_);
    std::swap(overflow_, o.overflow_);
  }

  T* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
  std::uint64_t overflow_ = 0;
};

}  // namespace stereonav
