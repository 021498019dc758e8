// The one π of the project (double; `static_cast<float>(kPi)` where float is wanted).
#pragma once

namespace stereonav {

constexpr double kPi = 3.14159265358979323846;

}  // namespace stereonav
