#pragma once
// Shared test and benchmark fixtures.

#include "whirl/calibration/camera_model.h"

namespace whirl::testing {

/// A D415-like colour camera at 640x480 with modest plumb_bob distortion.
inline calibration::CameraModel D415LikeCamera() {
  calibration::CameraModel c;
  c.fx_px = 615.2;
  c.fy_px = 614.8;
  c.cx_px = 321.3;
  c.cy_px = 238.7;
  c.distortion = {0.12, -0.23, 0.0008, -0.0006, 0.09};
  return c;
}

}  // namespace whirl::testing
