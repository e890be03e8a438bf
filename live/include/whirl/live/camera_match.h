#pragma once
/// @file Is the camera the robot streams the camera a file describes? A calibration, a scene or a
/// prior made with one camera is wrong for another (another unit, another resolution, another
/// stream profile), so every live session compares the robot's camera (its hello) with the
/// camera of the files it uses before it uses them.

#include <string>

#include "whirl/calibration/camera_model.h"

namespace whirl::live {

struct CameraTolerance {
  /// fx, fy, cx, cy may differ by this much (px): rounding in a YAML file, a factory
  /// calibration read twice. A calibration solved with --refine-intrinsics differs by more; give
  /// that calibration's difference here.
  double intrinsics_px = 1.0;
  /// Each distortion coefficient.
  double distortion = 0.01;
};

/// Throws std::invalid_argument naming `robot_where`, `file` and the first field that differs
/// (image size, fx, fy, cx, cy, a distortion coefficient), with both values.
void RequireSameCamera(const calibration::CameraModel& robot_camera, const std::string& robot_where,
                       const calibration::CameraModel& file_camera, const std::string& file,
                       const CameraTolerance& tolerance = {});

}  // namespace whirl::live
