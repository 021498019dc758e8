// Fixture of algo_dropped_status_does_not_compile: a Status result dropped on the floor must be a
// compile error (enum class [[nodiscard]] Status); with HANDLED the same call checked compiles.
#include "stereonav/algo/fixed/status.h"

stereonav::Status stage();

#if defined(HANDLED)
bool caller() { return stage() == stereonav::Status::kOk; }
#else
void caller() { stage(); }
#endif
