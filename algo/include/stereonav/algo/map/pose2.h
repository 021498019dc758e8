// Transitional: the pose and twist are stereonav::Pose2 / Twist2 (common/pose2.h). The map::
// names stay for app/run only, removed after its carve (issue 16).
#pragma once

#include "stereonav/algo/common/pose2.h"

namespace stereonav::map {
using Pose2 = stereonav::Pose2;    // app/run only, removed after the carve
using Twist2 = stereonav::Twist2;  // app/run only, removed after the carve
}  // namespace stereonav::map
