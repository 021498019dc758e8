# Included from the top-level CMakeLists.txt (so the CUDA language is enabled at the top, where every
# target that links stereonav_cuda can see it). STEREONAV_CUDA:
#   AUTO (default): build the kernels when a CUDA compiler is found, else the CPU-only stub;
#   ON: require a CUDA compiler; OFF: never look for one.
# Sets STEREONAV_CUDA_ENABLED. The project builds and tests without nvcc in AUTO and OFF.
set(STEREONAV_CUDA AUTO CACHE STRING "CUDA kernels for Jetson: AUTO, ON or OFF")
set_property(CACHE STEREONAV_CUDA PROPERTY STRINGS AUTO ON OFF)
string(TOUPPER "${STEREONAV_CUDA}" _sn_cuda)
if(NOT _sn_cuda MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "STEREONAV_CUDA must be AUTO, ON or OFF, not '${STEREONAV_CUDA}'")
endif()

set(STEREONAV_CUDA_ENABLED OFF)
if(NOT _sn_cuda STREQUAL "OFF")
  include(CheckLanguage)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    # Orin (sm_87) and Thor (sm_110), plus this machine's GPU when one answers nvidia-smi. Xavier
    # (sm_72) needs JetPack 5's CUDA 11.4: configure there with -DCMAKE_CUDA_ARCHITECTURES=72.
    if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES AND NOT DEFINED ENV{CUDAARCHS})
      set(_sn_archs 87 110)
      find_program(_sn_nvidia_smi nvidia-smi)
      if(_sn_nvidia_smi)
        execute_process(COMMAND ${_sn_nvidia_smi} --query-gpu=compute_cap --format=csv,noheader
                        OUTPUT_VARIABLE _sn_cc RESULT_VARIABLE _sn_rc ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
        if(_sn_rc EQUAL 0 AND _sn_cc MATCHES "^([0-9]+)\\.([0-9]+)")
          list(APPEND _sn_archs "${CMAKE_MATCH_1}${CMAKE_MATCH_2}")
          list(REMOVE_DUPLICATES _sn_archs)
        endif()
      endif()
      set(CMAKE_CUDA_ARCHITECTURES "${_sn_archs}" CACHE STRING "CUDA architectures (default: Orin, Thor, this host's GPU)")
    endif()
    enable_language(CUDA)
    set(STEREONAV_CUDA_ENABLED ON)
  elseif(_sn_cuda STREQUAL "ON")
    message(FATAL_ERROR "STEREONAV_CUDA=ON but no CUDA compiler was found (set CMAKE_CUDA_COMPILER or PATH)")
  endif()
endif()
message(STATUS "stereonav: CUDA kernels ${STEREONAV_CUDA_ENABLED} (STEREONAV_CUDA=${STEREONAV_CUDA}"
               ", architectures ${CMAKE_CUDA_ARCHITECTURES})")
