#include "whirl/live/camera_match.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace whirl::live {

void RequireSameCamera(const calibration::CameraModel& robot, const std::string& robot_where,
                       const calibration::CameraModel& file_camera, const std::string& file,
                       const CameraTolerance& tolerance) {
  const auto fail = [&](const std::string& field, double a, double b) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%s is %.6g, %s's is %.6g", field.c_str(), a, file.c_str(), b);
    throw std::invalid_argument("the camera of " + robot_where + " is not the camera of " + file + ": its " + buf +
                                " (calibrate again with this camera, or connect the camera that was calibrated)");
  };
  if (robot.width_px != file_camera.width_px || robot.height_px != file_camera.height_px) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "its frames are %dx%d, %s's %dx%d", robot.width_px, robot.height_px,
                  file.c_str(), file_camera.width_px, file_camera.height_px);
    throw std::invalid_argument("the camera of " + robot_where + " is not the camera of " + file + ": " + buf);
  }
  const std::pair<const char*, std::pair<double, double>> px[] = {{"fx", {robot.fx_px, file_camera.fx_px}},
                                                                   {"fy", {robot.fy_px, file_camera.fy_px}},
                                                                   {"cx", {robot.cx_px, file_camera.cx_px}},
                                                                   {"cy", {robot.cy_px, file_camera.cy_px}}};
  for (const auto& [name, v] : px) {
    if (!(std::abs(v.first - v.second) <= tolerance.intrinsics_px)) fail(name, v.first, v.second);
  }
  for (std::size_t k = 0; k < robot.distortion.size(); ++k) {
    if (!(std::abs(robot.distortion[k] - file_camera.distortion[k]) <= tolerance.distortion)) {
      fail("distortion coefficient " + std::to_string(k), robot.distortion[k], file_camera.distortion[k]);
    }
  }
}

}  // namespace whirl::live
