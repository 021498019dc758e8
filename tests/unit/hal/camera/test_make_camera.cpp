// make_camera: each scheme reaches its backend; bad URIs give nullptr and a message that says why.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "stereonav/hal/camera.h"

namespace stereonav::hal {
namespace {

std::string error_of(const std::string& uri) {
  std::string err;
  EXPECT_EQ(make_camera(uri, CameraOptions{}, &err), nullptr) << uri;
  return err;
}

TEST(MakeCamera, MalformedAndUnknownUrisAreRefused) {
  EXPECT_NE(error_of("").find("has no scheme"), std::string::npos);
  EXPECT_NE(error_of("/data/run1").find("has no scheme"), std::string::npos);
  EXPECT_NE(error_of(":x").find("has no scheme"), std::string::npos);
  EXPECT_NE(error_of("replay:").find("nothing after 'replay:'"), std::string::npos);
  EXPECT_NE(error_of("gige:?right=b").find("nothing after 'gige:'"), std::string::npos);
  EXPECT_NE(error_of("rtsp://cam").find("unknown scheme 'rtsp'"), std::string::npos);
  EXPECT_NE(error_of("sim:warehouse").find("made by the application (board/sim)"), std::string::npos);
  EXPECT_NE(error_of("replay:dir?speed=2").find("unknown parameter 'speed'"), std::string::npos);
}

TEST(MakeCamera, ReplayUriMakesAReplayCamera) {
  std::string err;
  auto cam = make_camera("replay:/nonexistent/recording", CameraOptions{}, &err);
  ASSERT_NE(cam, nullptr) << err;
  EXPECT_FALSE(cam->open(&err));  // made, not opened: the directory is checked by open()
  EXPECT_NE(err.find("is not a directory"), std::string::npos) << err;
}

TEST(MakeCamera, GigeUriReachesTheAravisBackendWhenBuilt) {
  std::string err;
  auto cam = make_camera("gige:cam?layout=pair", CameraOptions{}, &err);
  EXPECT_EQ(cam, nullptr);
  // Either the backend parsed the parameters, or the build says it has no GigE support.
  EXPECT_TRUE(err.find("layout=pair needs right=") != std::string::npos ||
              err.find("no GigE support") != std::string::npos)
      << err;
  auto ok = make_camera("gige:192.168.10.2?pixel=Mono8", CameraOptions{}, &err);
  EXPECT_TRUE(ok != nullptr || err.find("no GigE support") != std::string::npos) << err;
}

TEST(MakeCamera, UvcUriIsDispatched) {
  std::string err;
  auto cam = make_camera("uvc:", CameraOptions{}, &err);
  EXPECT_EQ(cam, nullptr);
  EXPECT_NE(err.find("nothing after 'uvc:'"), std::string::npos) << err;
}

}  // namespace
}  // namespace stereonav::hal
