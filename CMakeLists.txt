cmake_minimum_required(VERSION 3.22)
project(stereonav VERSION 0.1.0 DESCRIPTION "Stereo obstacle avoidance and navigation module" LANGUAGES CXX)
# Install rules without a COMPONENT are the robot's runtime (the stereonav .deb); headers and the
# CMake package are `dev` (stereonav-dev).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME runtime)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(STEREONAV_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
# Tests and benchmarks by default only when stereonav is the top-level project (not when a consumer
# adds it with add_subdirectory / FetchContent).
option(STEREONAV_BUILD_TESTS "Build the unit tests" ${PROJECT_IS_TOP_LEVEL})
option(STEREONAV_BUILD_BENCH "Build the benchmarks (Google Benchmark; PCL side-by-side when found)" ${PROJECT_IS_TOP_LEVEL})
# STEREONAV_CUDA=AUTO|ON|OFF: the CUDA kernels for Jetson (cuda/, docs/cuda.md); enables the CUDA language here.
include(cuda/cmake/stereonav_cuda_option.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Our own code is warning-free; third-party headers are included as SYSTEM.
add_library(stereonav_warnings INTERFACE)
target_compile_options(stereonav_warnings INTERFACE -Wall -Wextra -Werror -Wshadow -Wnon-virtual-dtor
  # `&` on comparisons is deliberate in the per-point loops: no short-circuit, so they vectorise.
  $<$<CXX_COMPILER_ID:Clang>:-Wno-bitwise-instead-of-logical>)

if(STEREONAV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# No FMA contraction: the same arithmetic written twice (fused and unfused passes, CPU and GPU) must
# round the same on every target; aarch64 GCC contracts by default and the paths then differ.
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>)
# Cross builds (toolchains/aarch64-jetson.cmake): how tests run target binaries under qemu.
include(cmake/stereonav_cross.cmake)

add_subdirectory(hal)
add_subdirectory(algo)
add_subdirectory(board)
add_subdirectory(app)

if(STEREONAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# After tests/: cuda/ adds its unit and gpu tests with stereonav_unit_test (a stub library without CUDA).
add_subdirectory(cuda)
# The CMake package for other projects (find_package(stereonav), the `dev` component).
include(cmake/stereonav_package.cmake)
# Packaging (CPack .deb with the systemd unit, udev rules, CAN bring-up) and deployment: flash/.
# Only for stereonav itself, not when a consumer adds it as a subdirectory.
if(PROJECT_IS_TOP_LEVEL)
  add_subdirectory(flash)
endif()
