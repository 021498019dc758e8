# Installation layout and the Debian package (CPack): `cpack -G DEB` in a build dir makes
# stereonav_<version>_<arch>.deb. Cross builds (toolchains/aarch64-jetson.cmake) give arm64.
#   /usr/bin/stereonav                               (app/CMakeLists.txt installs it)
#   /etc/stereonav/stereonav.yaml, board.yaml        run config and wiring (conffiles: kept on upgrade)
#   /usr/share/stereonav/board/<name>/board.yaml     every board file (stereonav run --board NAME)
#   /usr/lib/systemd/system/stereonav.service, stereonav-can@.service
#   /usr/lib/systemd/system-generators/stereonav-can-generator  (the CAN unit from can.interface)
#   /usr/lib/stereonav/stereonav-rotate-runs                    (the kept runs' outputs)
#   /usr/lib/udev/rules.d/70-stereonav.rules, /usr/lib/sysctl.d/60-stereonav-gige.conf
#   /usr/share/doc/stereonav/copyright (LICENSE), deploy.md
set(STEREONAV_DEB_BOARD "jetson-orin-nano" CACHE STRING "board/<name>/board.yaml copied to /etc/stereonav/board.yaml")
if(NOT EXISTS "${PROJECT_SOURCE_DIR}/board/${STEREONAV_DEB_BOARD}/board.yaml")
  message(FATAL_ERROR "STEREONAV_DEB_BOARD=${STEREONAV_DEB_BOARD}: no board/${STEREONAV_DEB_BOARD}/board.yaml")
endif()

install(FILES stereonav.yaml DESTINATION /etc/stereonav)
install(FILES "${PROJECT_SOURCE_DIR}/board/${STEREONAV_DEB_BOARD}/board.yaml" DESTINATION /etc/stereonav)
file(GLOB _boards LIST_DIRECTORIES true "${PROJECT_SOURCE_DIR}/board/*")
foreach(_dir IN LISTS _boards)
  if(EXISTS "${_dir}/board.yaml")
    get_filename_component(_name "${_dir}" NAME)
    install(FILES "${_dir}/board.yaml" DESTINATION share/stereonav/board/${_name})
  endif()
endforeach()
install(FILES systemd/stereonav.service systemd/stereonav-can@.service DESTINATION lib/systemd/system)
install(PROGRAMS systemd/stereonav-can-generator DESTINATION lib/systemd/system-generators)
install(PROGRAMS stereonav-rotate-runs DESTINATION lib/stereonav)
install(FILES udev/70-stereonav.rules DESTINATION lib/udev/rules.d)
install(FILES sysctl/60-stereonav-gige.conf DESTINATION lib/sysctl.d)
install(FILES ${PROJECT_SOURCE_DIR}/docs/deploy.md DESTINATION share/doc/stereonav)
# The licence as Debian's copyright file (Apache-2.0, the repository's LICENSE).
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION share/doc/stereonav RENAME copyright)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION share/doc/stereonav-dev RENAME copyright COMPONENT dev)

# The package's runtime dependencies, by Debian 12 name (the sysroot's). dpkg-shlibdeps cannot work
# from a bare sysroot (no dpkg database there), so they are listed; a JetPack (Ubuntu) target names
# its OpenCV differently: override, e.g. -DSTEREONAV_DEB_DEPENDS="libopencv, libaravis-0.8-0, ...".
set(STEREONAV_DEB_DEPENDS
    "libc6, libstdc++6, zlib1g, libpng16-16, libzstd1, libopencv-core406, libopencv-imgproc406, libopencv-calib3d406, libopencv-imgcodecs406, libaravis-0.8-0, libuvc0, libusb-1.0-0, libturbojpeg0, libgpiod2, adduser, iproute2"
    CACHE STRING "Depends: of the stereonav .deb")

if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE amd64)
endif()
set(CPACK_GENERATOR DEB)
# Two packages from the install components: stereonav (the robot: runtime) and stereonav-dev (the
# headers, static libraries and CMake package: cmake/stereonav_package.cmake).
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME stereonav)
set(CPACK_DEBIAN_DEV_PACKAGE_NAME stereonav-dev)
set(CPACK_COMPONENT_DEV_DESCRIPTION "stereonav libraries for other projects: find_package(stereonav)")
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "libeigen3-dev, zlib1g-dev, libpng-dev, libzstd-dev, pkg-config")
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_PACKAGE_NAME stereonav)
set(CPACK_PACKAGE_VENDOR stereonav)
set(CPACK_PACKAGE_CONTACT "stereonav maintainers <stereonav@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "${STEREONAV_DEB_DEPENDS}")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/conffiles ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm ${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_OUTPUT_FILE_PREFIX "${CMAKE_BINARY_DIR}/package")
include(CPack)

# flash/deploy.sh --dry-run prints each step for a given host and package, and changes nothing.
if(STEREONAV_BUILD_TESTS)
  add_test(NAME deploy_dry_run COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test-deploy-dry-run.sh
                                        ${CMAKE_CURRENT_SOURCE_DIR}/deploy.sh)
  set_tests_properties(deploy_dry_run PROPERTIES LABELS unit)
  # The service unit: FAULT (exit 3) not restarted, the state directory for the e-stop latch.
  add_test(NAME systemd_unit_fault_is_terminal COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test-unit-file.sh
                                                       ${CMAKE_CURRENT_SOURCE_DIR}/systemd/stereonav.service
                                                       ${CMAKE_CURRENT_SOURCE_DIR}/stereonav.yaml)
  set_tests_properties(systemd_unit_fault_is_terminal PROPERTIES LABELS unit)
  # The shipped run config passes check-config (with the simulator board: the Jetson boards lack
  # their calibration by design, which check-config then names).
  add_test(NAME shipped_config_is_valid
           COMMAND $<TARGET_FILE:stereonav> check-config --board sim --config ${CMAKE_CURRENT_SOURCE_DIR}/stereonav.yaml)
  set_tests_properties(shipped_config_is_valid PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION ": valid")
  add_test(NAME shipped_board_names_its_missing_calibration
           COMMAND $<TARGET_FILE:stereonav> check-config --board ${PROJECT_SOURCE_DIR}/board/${STEREONAV_DEB_BOARD}/board.yaml
                   --config ${CMAKE_CURRENT_SOURCE_DIR}/stereonav.yaml)
  set_tests_properties(shipped_board_names_its_missing_calibration PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "1 problem\n.*'camera.calibration': is required")
  # The CAN unit instance from the board's can.interface; the kept runs' rotation.
  add_test(NAME systemd_can_generator_and_run_rotation
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test-generator-and-rotation.sh ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(systemd_can_generator_and_run_rotation PROPERTIES LABELS unit)
endif()
