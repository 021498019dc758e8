// The allocation guard: counts heap allocations per thread (malloc family, and so every operator
// new, which libstdc++ routes through malloc). One mechanism for the app (report, or abort by
// config) and the tests (assert zero over N frames). Link the `stereonav_alloc_guard` object library
// into the executable to activate it.
#pragma once

#include <cstdint>

namespace stereonav::hal::alloc_guard {

// True when the guard's counting hooks are wired into this executable.
bool active();

// Allocations made by the calling thread since it started (never decreases).
std::uint64_t thread_allocations();

// Allocations made by every thread of the process since it started (never decreases). For code
// that hands work to library threads (OpenCV's parallel_for, Aravis's stream thread).
std::uint64_t process_allocations();

// A thread that serves people, not the robot (the live view's network thread: connections come and
// go, each allocates): from this call on its allocations are counted in outside_loop_allocations()
// instead of process_allocations(), so they are reported apart and never hidden.
void mark_thread_outside_loop();
std::uint64_t outside_loop_allocations();

// When enabled, the calling thread's next allocation prints a message and aborts the process:
// the firmware policy for "no heap in the loop". Per thread; off by default.
void set_abort_on_allocation(bool enabled);

// Counts the calling thread's allocations from construction on.
class Scope {
 public:
  Scope() : start_(thread_allocations()) {}
  std::uint64_t allocations() const { return thread_allocations() - start_; }

 private:
  std::uint64_t start_;
};

// Counts every thread's allocations from construction on (other threads' unrelated work counts too:
// use it where the process is otherwise quiet, as in a test).
class ProcessScope {
 public:
  ProcessScope() : start_(process_allocations()) {}
  std::uint64_t allocations() const { return process_allocations() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace stereonav::hal::alloc_guard
