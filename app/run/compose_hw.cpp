// Real-hardware composition root. The CAN and GPIO backends are separate libraries that a build
// may lack (no libgpiod on a host): their headers are on the include path exactly when their
// library is linked into the binary, so __has_include tells which ones this build has.
#include "run/compose_hw.h"

#include <cmath>
#include <string>

#include "run/can_tap.h"
#include "run/drive_config.h"
#include "run/exit_status.h"
#include "stereonav/hal/motor/canopen_drive.h"
#include "stereonav/hal/motor/odrive_drive.h"
#if __has_include("stereonav/hal/socketcan/socketcan_bus.h")
#include "stereonav/hal/socketcan/socketcan_bus.h"
#define STEREONAV_RUN_HAVE_SOCKETCAN 1
#endif
#if __has_include("stereonav/hal/gpiod/gpiod_lines.h")
#include "stereonav/hal/gpiod/gpiod_lines.h"
#define STEREONAV_RUN_HAVE_GPIOD 1
#endif

namespace stereonav::app {

class HardwareBoard {
 public:
  hal::SteadyClock clock;
  std::unique_ptr<hal::StereoCamera> camera;
#ifdef STEREONAV_RUN_HAVE_SOCKETCAN
  std::unique_ptr<hal::SocketCanBus> bus;
#endif
  std::unique_ptr<CanTap> tap;  // between the bus and the drive (the recording's /can)
  std::unique_ptr<hal::WheelDrive> drive;
#ifdef STEREONAV_RUN_HAVE_GPIOD
  hal::GpiodDigitalInput estop;
  hal::GpiodDigitalOutput status_led;
#endif
};

std::shared_ptr<HardwareBoard> compose_hardware_board(const BoardConfig& board, const RunConfig& config,
                                                      RunPorts* ports) {
  const std::string who = "board " + board.name + ": ";
  auto hw = std::make_shared<HardwareBoard>();
  // Order: everything that can be refused is checked before the controllers are touched.
  check_drive_safety(board, config);
  if (!board.estop_none && (board.estop_chip.empty() || board.estop_line < 0)) {
    throw ConfigFileError(who + "a real board needs an e-stop (gpio.estop_chip / estop_line) or 'estop: none'");
  }
  log_drive_safety(board, config, /*real_board=*/true);
  fill_hw_setup(board, config, ports);

  std::string error;
  hw->camera = hal::make_camera(board.camera_uri, hal::CameraOptions{}, &error);
  if (!hw->camera) throw ConfigFileError(who + "camera: " + error);

  hal::CanBus* bus_ptr = nullptr;
#ifdef STEREONAV_RUN_HAVE_SOCKETCAN
  hw->bus = std::make_unique<hal::SocketCanBus>(hw->clock);
  if (!hw->bus->open(board.can_interface.c_str())) throw DeviceError(who + "CAN: " + hw->bus->error());
  bus_ptr = hw->bus.get();
#endif
  if (bus_ptr == nullptr) throw ConfigFileError(who + "CAN: this build has no SocketCAN backend (hal/socketcan)");
  hw->tap = std::make_unique<CanTap>(*bus_ptr);
  hal::CanBus& bus = *hw->tap;
  hw->drive = make_board_drive(board, config, bus);

  if (!board.estop_chip.empty() && board.estop_line >= 0) {
#ifdef STEREONAV_RUN_HAVE_GPIOD
    hal::GpioLineConfig gc;
    gc.chip = board.estop_chip.c_str();
    gc.offset = static_cast<unsigned>(board.estop_line);
    gc.active_low = board.estop_active_low;
    if (!hw->estop.open(gc)) throw DeviceError(who + "e-stop: " + hw->estop.error());
    ports->estop = &hw->estop;
#else
    throw ConfigFileError(who + "e-stop line configured but this build has no libgpiod backend (hal/gpiod)");
#endif
  }

  if (board.led_line >= 0) {
#ifdef STEREONAV_RUN_HAVE_GPIOD
    hal::GpioLineConfig lc;
    lc.chip = board.led_chip.c_str();
    lc.offset = static_cast<unsigned>(board.led_line);
    lc.active_low = board.led_active_low;
    if (!hw->status_led.open(lc, false)) throw DeviceError(who + "status LED: " + hw->status_led.error());
    ports->status_led = &hw->status_led;
#else
    throw ConfigFileError(who + "status LED line configured but this build has no libgpiod backend (hal/gpiod)");
#endif
  }

  ports->clock = &hw->clock;
  ports->simulated_time = false;
  ports->camera = hw->camera.get();
  ports->drive = hw->drive.get();
  ports->bus = &bus;
  ports->can_tap = hw->tap.get();
  ports->pose = nullptr;  // wheel odometry
  ports->sim = nullptr;
  return hw;
}

std::string missing_calibration_text() {
  return "is required for a real camera. A calibration belongs to one camera, so no "
         "board ships one: make it with `stereonav calibrate --left 'L*.png' --right 'R*.png' --board COLSxROWS "
         "--square M --out stereo.yaml` (docs/calibration.md) or import another tool's with `stereonav calibration "
         "import --ros|--zed|--opencv ... --out stereo.yaml`, put it beside the board file (e.g. "
         "/etc/stereonav/stereo.yaml) and name it here (camera: calibration: stereo.yaml)";
}

void fill_hw_setup(const BoardConfig& board, const RunConfig& config, RunPorts* ports) {
  const std::string who = "board " + board.name + ": ";
  if (board.camera_calibration.empty()) throw ConfigFileError(who + "'camera.calibration' " + missing_calibration_text());
  try {
    ports->calibration = stereo::load_calibration(board.camera_calibration);
  } catch (const stereo::CalibrationError& e) {
    throw ConfigFileError(who + e.what());
  }
  ports->has_calibration = true;
  const stereo::StereoCalibration& cal = ports->calibration;
  ports->reproject.f_px = static_cast<float>(cal.K1[0]);
  ports->reproject.cx_px = static_cast<float>(cal.K1[2]);
  ports->reproject.cy_px = static_cast<float>(cal.K1[5]);
  ports->reproject.baseline_m = static_cast<float>(cal.baseline_m());
  ports->reproject.min_depth_m = 0.1f;
  ports->reproject.max_depth_m = 20.f;
  ports->board_name = board.name;
  if (config.map_width_m <= 0.0 && config.map_load.empty()) {
    ports->map_min_x_m = ports->map_min_y_m = -20.f;
    ports->map_max_x_m = ports->map_max_y_m = 20.f;
  }
}

std::unique_ptr<hal::WheelDrive> make_board_drive(const BoardConfig& board, const RunConfig& config, hal::CanBus& bus) {
  const std::string who = "board " + board.name + ": ";
  if (board.can_protocol == "odrive") {
    const hal::OdriveConfig oc = odrive_drive_config(board, config);
    if (const char* bad = hal::validate(oc)) throw ConfigFileError(who + "ODrive: " + bad);
    return std::make_unique<hal::OdriveDrive>(bus, oc);
  }
  const hal::CanopenConfig cc = canopen_drive_config(board, config);
  if (const char* bad = hal::validate(cc)) throw ConfigFileError(who + "CANopen: " + bad);
  return std::make_unique<hal::CanopenDrive>(bus, cc);
}

}  // namespace stereonav::app
