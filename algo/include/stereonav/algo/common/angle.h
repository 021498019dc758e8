// The one π of the project (double; `static_cast<float>(kPi)` where float is wanted) and the
// degree/radian conversions every area's configs use.
#pragma once

namespace stereonav {

constexpr double kPi = 3.14159265358979323846;

constexpr float deg_to_rad(float deg) { return deg * 0.017453292519943295f; }
constexpr float rad_to_deg(float rad) { return rad * 57.29577951308232f; }

}  // namespace stereonav
