// Named results for the loop: stages return a Status, never throw, never grow. [[nodiscard]]: a
// result is handled or counted where it is returned, never dropped silently (the compiler says so).
#pragma once

#include <cstdint>

namespace stereonav {

enum class [[nodiscard]] Status : std::uint8_t {
  kOk = 0,
  kCapacityExceeded,  // a fixed-capacity container or table was full; the excess is counted, not stored
  kInvalidArgument,   // a caller passed a parameter outside its documented range
  kNoFloor,           // RANSAC found no plane within the tilt limit with enough inliers
};

// The result of a fixed-capacity container's push_back/resize (FixedVector, PointCloud). The
// container counts every refusal itself (overflow(), which the stages report), so this result alone
// may be dropped; it converts to Status wherever it is checked.
class CountedStatus {
 public:
  constexpr CountedStatus(Status s) : s_(s) {}  // NOLINT(google-explicit-constructor)
  constexpr operator Status() const { return s_; }  // NOLINT(google-explicit-constructor)

 private:
  Status s_;
};

constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kCapacityExceeded: return "capacity_exceeded";
    case Status::kInvalidArgument: return "invalid_argument";
    case Status::kNoFloor: return "no_floor";
  }
  return "unknown";
}

}  // namespace stereonav
