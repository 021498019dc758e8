// Fixture of cuda_includes_check_rejects_app: an app header, which check_cuda_includes.cmake must reject.
#include "out/stage_timing.h"
