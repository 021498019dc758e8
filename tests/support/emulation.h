// What the cross-built tests need to know about running under qemu-user (tests/CMakeLists.txt
// defines STEREONAV_TEST_UNDER_EMULATION in the cross build).
#pragma once

namespace stereonav::test {

#ifdef STEREONAV_TEST_UNDER_EMULATION
inline constexpr bool kUnderEmulation = true;
#else
inline constexpr bool kUnderEmulation = false;
#endif

}  // namespace stereonav::test
