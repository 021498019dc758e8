// make_camera: the URI scheme picks the backend. Backends that are not built (no Aravis, no
// libuvc on this machine) give a clear error instead of a link failure.
#include <string>

#include "stereonav/hal/camera.h"
#include "stereonav/hal/replay/replay_camera.h"
#ifdef STEREONAV_HAVE_ARAVIS
#include "stereonav/hal/aravis/aravis_camera.h"
#endif
#ifdef STEREONAV_HAVE_UVC
#include "stereonav/hal/uvc/uvc_camera.h"
#endif

namespace stereonav::hal {
namespace uvc {}  // make_uvc_camera may live in hal:: or hal::uvc::; the using-directive finds either

std::unique_ptr<StereoCamera> make_camera(const std::string& uri, const CameraOptions& options, std::string* error) {
  std::string scratch;
  if (!error) error = &scratch;
  const std::size_t colon = uri.find(':');
  if (uri.empty() || colon == std::string::npos || colon == 0) {
    *error = "camera URI '" + uri + "' has no scheme: use replay:<dir>, gige:<name-or-address> or uvc:<vid:pid>";
    return nullptr;
  }
  const std::string scheme = uri.substr(0, colon);
  const std::string rest = uri.substr(colon + 1);
  if (rest.empty() || rest[0] == '?') {
    *error = "camera URI '" + uri + "': nothing after '" + scheme + ":' (a directory, camera name or device id)";
    return nullptr;
  }
  if (scheme == "replay") return replay::make_replay_camera(rest, options, error);
  if (scheme == "gige") {
#ifdef STEREONAV_HAVE_ARAVIS
    return aravis::make_gige_camera(rest, options, error);
#else
    *error = "camera URI '" + uri + "': this build has no GigE support (Aravis 0.8 was not found at build time)";
    return nullptr;
#endif
  }
  if (scheme == "uvc") {
#ifdef STEREONAV_HAVE_UVC
    using namespace uvc;
    return make_uvc_camera(rest, options, error);
#else
    *error = "camera URI '" + uri + "': this build has no USB camera support (libuvc was not found at build time)";
    return nullptr;
#endif
  }
  if (scheme == "sim") {
    *error = "camera URI '" + uri + "': sim: cameras are made by the application (board/sim), not by hal::make_camera";
    return nullptr;
  }
  *error = "camera URI '" + uri + "': unknown scheme '" + scheme + "' (known: replay, gige, uvc; sim in the app)";
  return nullptr;
}

}  // namespace stereonav::hal
