// Fixture of cuda_includes_check_rejects_app: an app header, which tests/support/check_includes.cmake must reject for cuda/.
#include "out/stage_timing.h"
