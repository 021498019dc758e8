# Hardware-in-the-loop: each tests/hil/scenarios/<name>.sh is one ctest `hil.<name>` (label hil)
# that boots a qemu VM with a real vcan0 (run_vm.sh) and runs the scenario inside. See docs/hil.md.
find_program(STEREONAV_BASH bash REQUIRED)

# Programs for the VM (socketcan_hil_test and hil-odrive-drive judge themselves with PASS/FAIL
# lines; hil-replay-floor writes a replay: recording) and the host-side candump checker.
add_executable(socketcan_hil_test socketcan_hil_test.cpp)
target_link_libraries(socketcan_hil_test PRIVATE stereonav_hal_socketcan stereonav_warnings)

# The simulated ODrive on SocketCAN (board/sim SimOdrive) and the drive side (OdriveDrive behind
# the SetpointGate), both for the VM; the candump checker runs on the host.
add_executable(stereonav-sim-odrive sim_odrive_main.cpp)
target_link_libraries(stereonav-sim-odrive PRIVATE stereonav_sim stereonav_hal_socketcan stereonav_warnings)
add_executable(hil-odrive-drive hil_odrive_drive.cpp)
target_link_libraries(hil-odrive-drive PRIVATE stereonav_hal_motor stereonav_hal_socketcan stereonav_algo
                      stereonav_warnings)
add_executable(hil-check-candump check_candump.cpp)
target_link_libraries(hil-check-candump PRIVATE stereonav_warnings)
# A `replay:` recording of an empty floor and its calibration, for the hardware-composition scenario.
find_package(ZLIB REQUIRED)
add_executable(hil-replay-floor replay_floor_main.cpp)
target_link_libraries(hil-replay-floor PRIVATE ZLIB::ZLIB stereonav_warnings)

# A UVC stereo camera in user space, imported by the VM's vhci-hcd over USB/IP (and the checker of
# the frames `grab --save` wrote from it).
add_executable(stereonav-uvc-usbip uvc_usbip_camera.cpp)
target_link_libraries(stereonav-uvc-usbip PRIVATE stereonav_io stereonav_warnings)
if(TARGET PkgConfig::TURBOJPEG)
  target_link_libraries(stereonav-uvc-usbip PRIVATE PkgConfig::TURBOJPEG)
  target_compile_definitions(stereonav-uvc-usbip PRIVATE STEREONAV_HIL_MJPEG=1)
endif()

set(_hil_programs socketcan_hil_test stereonav-sim-odrive hil-odrive-drive hil-check-candump hil-replay-floor
    stereonav-uvc-usbip)

# Every program, the app included (app/ is added before tests/), is offered to every scenario; a
# scenario copies into its VM only the ones it names in HIL_PROGRAMS (the run_* ones name stereonav).
set(_hil_program_args --program stereonav=$<TARGET_FILE:stereonav>)
foreach(_p IN LISTS _hil_programs)
  list(APPEND _hil_program_args --program ${_p}=$<TARGET_FILE:${_p}>)
endforeach()

file(GLOB _hil_scenarios CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.sh)
foreach(_scenario IN LISTS _hil_scenarios)
  get_filename_component(_name ${_scenario} NAME_WE)
  add_test(NAME hil.${_name}
           COMMAND ${STEREONAV_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/run_vm.sh
                   --scenario ${_scenario} --work ${CMAKE_CURRENT_BINARY_DIR}/vm/${_name}
                   --logs ${CMAKE_CURRENT_BINARY_DIR}
                   ${_hil_program_args})
  # Alone: the scenarios judge timing (control rate, timeouts) and TCG has no CPU to spare.
  set_tests_properties(hil.${_name} PROPERTIES LABELS hil TIMEOUT 240 RUN_SERIAL TRUE)
endforeach()

# The harness itself: without qemu, or without the kernel, a HIL test fails and says what to install.
add_test(NAME hil.harness_fails_without_qemu
         COMMAND ${CMAKE_COMMAND} -E env HIL_QEMU=stereonav-no-such-qemu
                 ${STEREONAV_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/run_vm.sh
                 --scenario ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/socketcan.sh
                 --work ${CMAKE_CURRENT_BINARY_DIR}/vm/harness_no_qemu ${_hil_program_args})
add_test(NAME hil.harness_fails_without_kernel
         COMMAND ${CMAKE_COMMAND} -E env HIL_KERNEL_VERSION=0.0.0-no-such-kernel
                 ${STEREONAV_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/run_vm.sh
                 --scenario ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/socketcan.sh
                 --work ${CMAKE_CURRENT_BINARY_DIR}/vm/harness_no_kernel ${_hil_program_args})
# Pass only on the failure message (the exit status alone could be any other failure).
set_tests_properties(hil.harness_fails_without_qemu PROPERTIES LABELS hil
  PASS_REGULAR_EXPRESSION "FAIL: stereonav-no-such-qemu not found: install .*Debian package qemu-system-x86")
set_tests_properties(hil.harness_fails_without_kernel PROPERTIES LABELS hil
  PASS_REGULAR_EXPRESSION "FAIL: HIL_KERNEL_VERSION=0.0.0-no-such-kernel: no CAN modules .*Debian package linux-image-amd64")

# The candump checker rejects hand-written logs with one fault each (no VM needed).
add_test(NAME hil.checker_rejects_bad_logs
         COMMAND ${STEREONAV_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/test_check_candump.sh
                 $<TARGET_FILE:hil-check-candump> ${CMAKE_CURRENT_BINARY_DIR}/checker_logs)
set_tests_properties(hil.checker_rejects_bad_logs PROPERTIES LABELS hil)
