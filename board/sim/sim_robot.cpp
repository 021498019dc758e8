// Diff-drive body integration.
#include "stereonav/sim/sim_robot.h"

#include <cmath>

namespace stereonav::sim {

namespace {
constexpr double kTwoPi = 6.283185307179586;
}

Twist2 SimRobot::twist() const {
  const double vl = wheel_[0] * kTwoPi * g_.wheel_radius_m, vr = wheel_[1] * kTwoPi * g_.wheel_radius_m;
  return {static_cast<float>(0.5 * (vl + vr)), static_cast<float>((vr - vl) / g_.track_m)};
}

void SimRobot::step(double dt_s) {
  if (!(dt_s > 0.0)) return;
  const double dmax = g_.wheel_accel_turns_s2 * dt_s;
  double mean[2];
  for (int k = 0; k < 2; ++k) {
    const double before = wheel_[k];
    double d = target_[k] - wheel_[k];
    d = d > dmax ? dmax : (d < -dmax ? -dmax : d);
    wheel_[k] += d;
    mean[k] = 0.5 * (before + wheel_[k]);  // trapezoid over the step
    position_[k] += mean[k] * dt_s;
  }
  const double vl = mean[0] * kTwoPi * g_.wheel_radius_m, vr = mean[1] * kTwoPi * g_.wheel_radius_m;
  const double v = 0.5 * (vl + vr), w = (vr - vl) / g_.track_m;
  const double yaw = pose_.yaw_rad;
  double x = pose_.x_m, y = pose_.y_m;
  if (std::fabs(w) < 1e-9) {
    x += v * dt_s * std::cos(yaw);
    y += v * dt_s * std::sin(yaw);
  } else {  // exact arc
    const double r = v / w, yaw1 = yaw + w * dt_s;
    x += r * (std::sin(yaw1) - std::sin(yaw));
    y -= r * (std::cos(yaw1) - std::cos(yaw));
  }
  distance_m_ += std::fabs(v) * dt_s;
  pose_.x_m = static_cast<float>(x);
  pose_.y_m = static_cast<float>(y);
  pose_.yaw_rad = static_cast<float>(std::remainder(yaw + w * dt_s, kTwoPi));
}

void SimRobot::push(float dx_m, float dy_m, float dyaw_rad) {
  pose_.x_m += dx_m;
  pose_.y_m += dy_m;
  pose_.yaw_rad = static_cast<float>(std::remainder(static_cast<double>(pose_.yaw_rad) + dyaw_rad, kTwoPi));
}

}  // namespace stereonav::sim
