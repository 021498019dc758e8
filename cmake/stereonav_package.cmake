# The CMake package (find_package(stereonav)): the libraries other projects reuse — stereonav::algo
# (the pipeline stages, Eigen only), stereonav::io (the file formats), stereonav::hal (the platform
# interfaces) and the hal backends that need nothing outside the C++ library and Linux
# (stereonav::hal_motor, stereonav::hal_fake, stereonav::hal_socketcan) — with their headers,
# stereonavConfig.cmake and a version file, in the `dev` install component (the stereonav-dev .deb).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(_stereonav_exported stereonav_warnings stereonav_hal stereonav_algo stereonav_io stereonav_hal_motor stereonav_hal_fake)
if(TARGET stereonav_hal_socketcan)
  list(APPEND _stereonav_exported stereonav_hal_socketcan)
endif()
foreach(_t IN LISTS _stereonav_exported)
  get_target_property(_type ${_t} TYPE)
  string(REPLACE "stereonav_" "" _export_name ${_t})
  set_target_properties(${_t} PROPERTIES EXPORT_NAME ${_export_name})
  if(NOT _type STREQUAL "INTERFACE_LIBRARY")
    # Each library's public header directory (as its CMakeLists set it): used from there in the
    # build, installed into <prefix>/include.
    get_target_property(_dirs ${_t} INTERFACE_INCLUDE_DIRECTORIES)
    set(_wrapped "")
    foreach(_d IN LISTS _dirs)
      list(APPEND _wrapped "$<BUILD_INTERFACE:${_d}>")
      install(DIRECTORY ${_d}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
    endforeach()
    list(APPEND _wrapped "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
    set_property(TARGET ${_t} PROPERTY INTERFACE_INCLUDE_DIRECTORIES "${_wrapped}")
  endif()
endforeach()
# The warnings target is the build's own (-Werror ...): exported empty of options for consumers, as
# it is linked only privately.
install(TARGETS ${_stereonav_exported} EXPORT stereonavTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(_cfg_dir ${CMAKE_INSTALL_LIBDIR}/cmake/stereonav)
install(EXPORT stereonavTargets NAMESPACE stereonav:: DESTINATION ${_cfg_dir} COMPONENT dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/stereonavConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/stereonavConfig.cmake INSTALL_DESTINATION ${_cfg_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/stereonavConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/stereonavConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/stereonavConfigVersion.cmake
        DESTINATION ${_cfg_dir} COMPONENT dev)
