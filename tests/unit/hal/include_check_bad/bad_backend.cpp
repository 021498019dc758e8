// Not built: the input of hal_includes_check_refuses_a_bad_include, a hal file that includes from
// the layers above hal (each line below must be named by tests/support/check_includes.cmake with the hal rule).
#include <cstdint>

#include "stereonav/algo/control/setpoint_gate.h"
#include "run/loop.h"
#include "stereonav/hal/clock.h"
#include <stereonav/sim/sim_odrive.h>
#include "local_header.h"
