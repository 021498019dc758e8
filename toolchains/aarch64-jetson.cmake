# Cross-compiling stereonav for a Jetson (aarch64 Linux) from an x86-64 Debian 12 host.
#
#   cmake -S . -B build/cross-aarch64 -DCMAKE_TOOLCHAIN_FILE=toolchains/aarch64-jetson.cmake \
#         -DSTEREONAV_SYSROOT=build/sysroot-aarch64
#
# STEREONAV_SYSROOT: an arm64 root with the -dev libraries: toolchains/make-sysroot.sh builds one from
# Debian 12 arm64 packages, or a JetPack (L4T) root filesystem (docs/deploy.md). Relative paths are
# taken from the source tree. Tests run under qemu-aarch64-static with the sysroot as its library root.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(STEREONAV_SYSROOT "" CACHE PATH "arm64 sysroot (toolchains/make-sysroot.sh, or a JetPack rootfs)")
# The toolchain file is read again by every try_compile, where the cache is not set: pass it down.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES STEREONAV_SYSROOT)
if(NOT STEREONAV_SYSROOT AND DEFINED ENV{STEREONAV_SYSROOT})
  set(STEREONAV_SYSROOT "$ENV{STEREONAV_SYSROOT}")
endif()
if(NOT STEREONAV_SYSROOT)
  message(FATAL_ERROR "Set -DSTEREONAV_SYSROOT=<arm64 sysroot> (toolchains/make-sysroot.sh builds one)")
endif()
get_filename_component(_stereonav_sysroot "${STEREONAV_SYSROOT}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_LIST_DIR}/..")
if(NOT EXISTS "${_stereonav_sysroot}/usr/include")
  message(FATAL_ERROR "STEREONAV_SYSROOT=${_stereonav_sysroot} has no usr/include: not a sysroot")
endif()

set(_triple aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${_triple}-gcc)
set(CMAKE_CXX_COMPILER ${_triple}-g++)
set(CMAKE_SYSROOT "${_stereonav_sysroot}")
set(CMAKE_LIBRARY_ARCHITECTURE ${_triple})

# Headers, libraries and CMake packages only from the sysroot; programs (pkg-config, protoc) from the host.
set(CMAKE_FIND_ROOT_PATH "${_stereonav_sysroot}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config reads only the sysroot's .pc files and prefixes their paths with it.
set(ENV{PKG_CONFIG_DIR} "")
set(ENV{PKG_CONFIG_PATH} "")
set(ENV{PKG_CONFIG_LIBDIR}
    "${_stereonav_sysroot}/usr/lib/${_triple}/pkgconfig:${_stereonav_sysroot}/usr/lib/pkgconfig:${_stereonav_sysroot}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${_stereonav_sysroot}")

# Shared libraries that the sysroot's libraries need (OpenCV's own dependencies) are found there too.
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,-rpath-link,${_stereonav_sysroot}/usr/lib/${_triple}:${_stereonav_sysroot}/lib/${_triple}")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "${CMAKE_EXE_LINKER_FLAGS_INIT}")

# ctest (and gtest_discover_tests at build time) runs the arm64 binaries through qemu.
find_program(STEREONAV_QEMU_AARCH64 qemu-aarch64-static)
if(STEREONAV_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${STEREONAV_QEMU_AARCH64};-L;${_stereonav_sysroot}")
else()
  message(WARNING "qemu-aarch64-static not found: cross-built tests cannot run (apt-get install qemu-user-static)")
endif()

# CUDA only when the sysroot carries the aarch64 CUDA target (a JetPack rootfs with cuda-cross
# libraries does; a Debian sysroot does not). The project enables CUDA itself when it finds a compiler.
set(_cuda_target "${_stereonav_sysroot}/usr/local/cuda/targets/aarch64-linux")
if(EXISTS "${_cuda_target}/lib/libcudart.so")
  set(STEREONAV_CROSS_CUDA ON)
  find_program(_nvcc nvcc HINTS /usr/local/cuda/bin)
  if(_nvcc)
    set(CMAKE_CUDA_COMPILER "${_nvcc}")
    set(CMAKE_CUDA_HOST_COMPILER ${_triple}-g++)
    set(CMAKE_CUDA_FLAGS_INIT "--target-directory aarch64-linux")
  endif()
else()
  set(STEREONAV_CROSS_CUDA OFF)
  # No arm64 CUDA runtime to link: keep cuda/ on its CPU stub, even where the host has an nvcc
  # (cuda/cmake/stereonav_cuda_option.cmake reads STEREONAV_CUDA; an explicit -D still wins).
  set(STEREONAV_CUDA OFF CACHE STRING "CUDA kernels for Jetson: AUTO, ON or OFF")
endif()
