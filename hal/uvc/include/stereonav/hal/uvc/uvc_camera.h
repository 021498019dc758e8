// uvc:<vid:pid[:serial]>[?width=W&height=H&fps=F&format=yuyv|mjpeg]: side-by-side stereo USB
// Video Class cameras (ZED / ELP style: one W x H image, left half = left camera) through libuvc
// on libusb. See docs/camera-uvc.md.
#pragma once

#include <memory>
#include <string>

#include "stereonav/hal/camera.h"

namespace stereonav::hal::uvc {

// `spec` is the URI without the `uvc:` scheme. nullptr with `error` set when it is malformed;
// the camera is not opened yet (open() finds the device).
std::unique_ptr<StereoCamera> make_uvc_camera(const std::string& spec, const CameraOptions& options,
                                              std::string* error);

}  // namespace stereonav::hal::uvc
