// Two ways to see every allocation, chosen at compile time:
//  - normal builds replace glibc's malloc family (glibc documents this as supported) and forward to
//    the __libc_* entry points;
//  - sanitizer builds must leave malloc to ASan, which offers allocation hooks instead.
#include "stereonav/hal/alloc_guard.h"

#include <unistd.h>

#include <atomic>
#include <cstddef>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__)
#define STEREONAV_GUARD_USE_SANITIZER_HOOKS 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define STEREONAV_GUARD_USE_SANITIZER_HOOKS 1
#endif
#endif

namespace {

// initial-exec TLS lives in the executable's static TLS block: touching it never allocates.
__attribute__((tls_model("initial-exec"))) thread_local std::uint64_t t_allocations = 0;
__attribute__((tls_model("initial-exec"))) thread_local bool t_abort_on_allocation = false;
__attribute__((tls_model("initial-exec"))) thread_local bool t_outside_loop = false;

// Every thread's allocations together: library worker threads (OpenCV's, Aravis's) count too.
std::atomic<std::uint64_t> g_allocations{0};
std::atomic<std::uint64_t> g_outside_loop{0};  // threads marked outside the loop (the live view's)

inline void on_allocation() {
  ++t_allocations;
  (t_outside_loop ? g_outside_loop : g_allocations).fetch_add(1, std::memory_order_relaxed);
  if (t_abort_on_allocation) {
    t_abort_on_allocation = false;  // let abort() and the message itself proceed
    static const char kMsg[] = "stereonav: heap allocation in a no-allocation section; aborting\n";
    ssize_t ignored = write(2, kMsg, sizeof(kMsg) - 1);
    (void)ignored;
    std::abort();
  }
}

}  // namespace

namespace stereonav::hal::alloc_guard {

bool active() { return true; }
std::uint64_t thread_allocations() { return t_allocations; }
std::uint64_t process_allocations() { return g_allocations.load(std::memory_order_relaxed); }
void set_abort_on_allocation(bool enabled) { t_abort_on_allocation = enabled; }
void mark_thread_outside_loop() { t_outside_loop = true; }
std::uint64_t outside_loop_allocations() { return g_outside_loop.load(std::memory_order_relaxed); }

}  // namespace stereonav::hal::alloc_guard

#if defined(STEREONAV_GUARD_USE_SANITIZER_HOOKS)

// Declared here: GCC's Debian packages do not ship <sanitizer/allocator_interface.h>, but both
// GCC's and clang's ASan runtimes export this function.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void malloc_hook(const volatile void*, std::size_t) { on_allocation(); }
void free_hook(const volatile void*) {}
struct InstallHooks {
  InstallHooks() { __sanitizer_install_malloc_and_free_hooks(malloc_hook, free_hook); }
} g_install_hooks;
}  // namespace

#else

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  on_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  on_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  on_allocation();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t n) {
  on_allocation();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  on_allocation();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  on_allocation();
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr && n != 0) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* valloc(std::size_t n) {
  on_allocation();
  return __libc_memalign(static_cast<std::size_t>(sysconf(_SC_PAGESIZE)), n);
}
}  // extern "C"

#endif
