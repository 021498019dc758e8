# algo/: the pipeline stages. Pure C++17 + Eigen: this target may link Eigen and nothing else
# (no OpenCV, no OS headers, no hal/); the check below and the algo_purity test enforce it.
# One library of every stage: src/<area>/<stage>.cpp beside include/stereonav/algo/<area>/<stage>.h.
file(GLOB _algo_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*/*.cpp)
file(GLOB _algo_loose CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(_algo_loose)
  message(FATAL_ERROR "algo/src mirrors the header areas: move ${_algo_loose} into src/<area>/")
endif()
add_library(stereonav_algo STATIC ${_algo_sources})
add_library(stereonav::algo ALIAS stereonav_algo)
target_include_directories(stereonav_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereonav_algo PUBLIC Eigen3::Eigen PRIVATE stereonav_warnings)
# No exceptions or RTTI needed by the stages; keep them out of the hot path's code size.
# -fno-trapping-math lets GCC if-convert the comparisons of the per-point loops so they vectorise
# (we never enable FP exceptions; results are unchanged, unlike -ffast-math).
target_compile_options(stereonav_algo PRIVATE -fno-exceptions -fno-trapping-math)

get_target_property(_algo_links stereonav_algo LINK_LIBRARIES)
foreach(_lib IN LISTS _algo_links)
  string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" _lib "${_lib}")
  if(NOT _lib MATCHES "^(Eigen3::Eigen|stereonav_warnings)$")
    message(FATAL_ERROR "stereonav_algo must link Eigen only, found: ${_lib}")
  endif()
endforeach()
