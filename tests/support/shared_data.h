// The one place tests find ../shared/data (real clouds, maps and stereo pairs kept beside the
// project), and what a test does when it is missing: skip on a developer's machine, FAIL in CI,
// which has the data (a missing checkout must not pass the suite as a row of skips).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#ifndef STEREONAV_SHARED_DATA
#error "STEREONAV_SHARED_DATA must name the shared data directory (tests/CMakeLists.txt sets it)"
#endif

namespace stereonav::test {

// $STEREONAV_SHARED_DATA when set and non-empty (a data checkout elsewhere), else the directory
// beside the project that the build recorded.
inline std::string shared_data_dir() {
  const char* env = std::getenv("STEREONAV_SHARED_DATA");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string(STEREONAV_SHARED_DATA);
}

// A path under the shared data directory, e.g. shared_data("pcl/stereo_left.pcd").
inline std::string shared_data(const std::string& relative) { return shared_data_dir() + "/" + relative; }

// True in CI: the environment variable CI set to anything but "", "0" or "false" (CI services set
// CI=true). There the data must be present.
inline bool shared_data_required() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && *ci != '\0' && std::strcmp(ci, "0") != 0 && std::strcmp(ci, "false") != 0;
}

}  // namespace stereonav::test

// In a test body (or SetUp, or a void helper): when `path` does not exist, FAIL under CI and skip
// otherwise, naming the path either way.
#define STEREONAV_REQUIRE_SHARED_DATA(path)                                                              \
  do {                                                                                                   \
    const std::string sn_required_ = (path);                                                             \
    std::error_code sn_ec_;                                                                              \
    if (!std::filesystem::exists(sn_required_, sn_ec_)) {                                                \
      if (::stereonav::test::shared_data_required()) {                                                   \
        FAIL() << "shared data missing in CI (CI is set): " << sn_required_                             \
               << " (check out ../shared/data or set STEREONAV_SHARED_DATA)";                            \
      } else {                                                                                           \
        GTEST_SKIP() << "shared data not found: " << sn_required_                                        \
                     << " (check out ../shared/data or set STEREONAV_SHARED_DATA; under CI this fails)"; \
      }                                                                                                  \
    }                                                                                                    \
  } while (0)
