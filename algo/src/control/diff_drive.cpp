// Differential-drive kinematics (see the header for the equations).
#include <cmath>

#include "stereonav/algo/control/diff_drive_kinematics.h"

namespace stereonav::control {
namespace {
constexpr double kTwoPi = 6.283185307179586;
bool positive(double x) { return std::isfinite(x) && x > 0.0; }
}  // namespace

ConfigError validate(const DiffDriveConfig& c) {
  if (!positive(c.wheel_radius_m)) return "wheel_radius_m";
  if (!positive(c.track_width_m)) return "track_width_m";
  if (!positive(c.gear_ratio)) return "gear_ratio";
  if (!positive(c.max_axis_turns_s)) return "max_axis_turns_s";
  for (double d : c.direction) {
    if (d != 1.0 && d != -1.0) return "direction";
  }
  return nullptr;
}

bool DiffDriveKinematics::to_axis(const Twist2d& t, double axis_turns_s[2]) const {
  if (!std::isfinite(t.v_mps) || !std::isfinite(t.omega_radps)) {
    axis_turns_s[0] = axis_turns_s[1] = 0.0;
    return true;
  }
  const double half = 0.5 * c_.track_width_m;
  const double k = c_.gear_ratio / (kTwoPi * c_.wheel_radius_m);
  double a[2] = {(t.v_mps - t.omega_radps * half) * k * c_.direction[0],
                 (t.v_mps + t.omega_radps * half) * k * c_.direction[1]};
  const double peak = std::fmax(std::fabs(a[0]), std::fabs(a[1]));
  const bool scaled = peak > c_.max_axis_turns_s;
  const double s = scaled ? c_.max_axis_turns_s / peak : 1.0;
  axis_turns_s[0] = a[0] * s;
  axis_turns_s[1] = a[1] * s;
  return scaled;
}

void DiffDriveKinematics::axis_to_wheel_m(const double axis_turns[2], double wheel_m[2]) const {
  const double k = kTwoPi * c_.wheel_radius_m / c_.gear_ratio;
  wheel_m[0] = axis_turns[0] * c_.direction[0] * k;
  wheel_m[1] = axis_turns[1] * c_.direction[1] * k;
}

Twist2d DiffDriveKinematics::from_axis(const double axis_turns_s[2]) const {
  double w[2];
  axis_to_wheel_m(axis_turns_s, w);
  return Twist2d{0.5 * (w[0] + w[1]), (w[1] - w[0]) / c_.track_width_m};
}

}  // namespace stereonav::control
