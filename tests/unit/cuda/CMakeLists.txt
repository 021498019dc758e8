# Host tests of cuda/ (label unit, run everywhere): the per-element code shared by the CPU stages and
# the kernels, and the host API's no-device behaviour.
stereonav_unit_test(test_shared_kernels SOURCES test_shared_kernels.cpp LIBS stereonav_algo)
stereonav_unit_test(test_cuda_api SOURCES test_cuda_api.cpp LIBS stereonav_cuda stereonav_algo)
stereonav_unit_test(test_gpu_sgm_host SOURCES test_gpu_sgm_host.cpp LIBS stereonav_cuda stereonav_algo)

if(STEREONAV_CUDA_ENABLED)
  # The library holds device code for Jetson Orin (sm_87): `cuobjdump --list-elf` on the archive, or
  # a reader of the fat binary container where the toolkit has no cuobjdump (as on the dev machines).
  find_program(STEREONAV_CUOBJDUMP cuobjdump HINTS ${CUDAToolkit_BIN_DIR})
  find_program(STEREONAV_PYTHON3 python3)
  add_test(NAME cuda_library_has_sm_87
           COMMAND ${CMAKE_COMMAND} -DCUOBJDUMP=${STEREONAV_CUOBJDUMP} -DPYTHON=${STEREONAV_PYTHON3}
                   -DLIB=$<TARGET_FILE:stereonav_cuda> -DARCH=sm_87 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_cuda_arch.cmake)
  set_tests_properties(cuda_library_has_sm_87 PROPERTIES LABELS unit)
endif()

# cuda/ may include only algo (and the C++, Eigen and CUDA libraries): nothing of app/, hal/, board/.
# Allowed: stereonav/algo/, stereonav/cuda/, Eigen/, cub/, thrust/, cuda/std/ and names without a
# folder (the C++ library, <cuda_runtime_api.h>, cuda/src's own "check.h").
set(_cuda_allow "^(stereonav/(algo|cuda)/|Eigen/|cub/|thrust/|cuda/std/|[^/]+$)")
add_test(NAME cuda_includes_only_algo
         COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/cuda -DROOM=cuda/ "-DALLOW=${_cuda_allow}"
                 -P ${PROJECT_SOURCE_DIR}/tests/support/check_includes.cmake)
# ...and the check fails on a file that includes an app header.
add_test(NAME cuda_includes_check_rejects_app
         COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/include_check_bad -DROOM=fixture
                 "-DALLOW=${_cuda_allow}" -P ${PROJECT_SOURCE_DIR}/tests/support/check_includes.cmake)
set_tests_properties(cuda_includes_only_algo cuda_includes_check_rejects_app PROPERTIES LABELS unit)
set_tests_properties(cuda_includes_check_rejects_app PROPERTIES WILL_FAIL TRUE)
