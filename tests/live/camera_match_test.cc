#include "whirl/live/camera_match.h"

#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "fixtures.h"

namespace whirl::live {
namespace {

calibration::CameraModel D415() { return testing::D415LikeCamera(); }

std::string Refusal(const calibration::CameraModel& robot, const calibration::CameraModel& file) {
  try {
    RequireSameCamera(robot, "the robot at tcp://stretch:4710", file, "calibration.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RequireSameCamera, TheSameCameraWithinItsRoundingPasses) {
  calibration::CameraModel file = D415();
  file.fx_px += 0.4;  // a YAML's rounding, a factory calibration read twice
  file.distortion[0] += 0.005;
  EXPECT_EQ(Refusal(D415(), file), "");
}

TEST(RequireSameCamera, AnotherFocalLengthIsRefusedNamingTheFieldBothValuesAndTheFile) {
  calibration::CameraModel file = D415();
  file.fx_px += 12.0;
  const std::string why = Refusal(D415(), file);
  EXPECT_NE(why.find("the camera of the robot at tcp://stretch:4710 is not the camera of calibration.yaml"),
            std::string::npos) << why;
  EXPECT_NE(why.find("fx is 615.2, calibration.yaml's is 627.2"), std::string::npos) << why;
}

TEST(RequireSameCamera, AnotherResolutionAndAnotherDistortionAreRefused) {
  calibration::CameraModel small = D415();
  small.width_px = 1280;
  small.height_px = 720;
  EXPECT_NE(Refusal(D415(), small).find("its frames are 640x480, calibration.yaml's 1280x720"), std::string::npos);
  calibration::CameraModel k3 = D415();
  k3.distortion[4] = 0.2;
  EXPECT_NE(Refusal(D415(), k3).find("distortion coefficient 4 is 0.09"), std::string::npos) << Refusal(D415(), k3);
}

TEST(RequireSameCamera, ANanIntrinsicIsRefused) {
  calibration::CameraModel file = D415();
  file.cy_px = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(Refusal(D415(), file).find("cy is"), std::string::npos);
}

}  // namespace
}  // namespace whirl::live
