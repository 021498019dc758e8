// Named results for the loop: stages return a Status, never throw, never grow.
#pragma once

#include <cstdint>

namespace stereonav {

enum class Status : std::uint8_t {
  kOk = 0,
  kCapacityExceeded,  // a fixed-capacity container or table was full; the excess is counted, not stored
  kInvalidArgument,   // a caller passed a parameter outside its documented range
  kNoFloor,           // RANSAC found no plane within the tilt limit with enough inliers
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
