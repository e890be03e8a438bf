#pragma once
/// @file Re-checking a calibration on new frames (`whirl calibrate check`, and the live training's
/// gate): X_BC re-estimated from the new frames with the tag's mount held at the stored X_MT and
/// the stored intrinsics, then compared with the stored X_BC. The camera has moved when the
/// difference exceeds the limits; the check is inconclusive when the new frames determine the
/// camera no finer than the limits (2σ).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "whirl/calibration/camera_to_base.h"
#include "whirl/calibration/dataset.h"
#include "whirl/common/pose.h"

namespace whirl::calibration {

struct CheckLimits {
  double max_translation_m = 0.005;
  double max_rotation_rad = 0.3 * M_PI / 180.0;
};

enum class CheckVerdict { kHolds, kMoved, kInconclusive };
const char* ToString(CheckVerdict verdict);

struct CalibrationCheck {
  CheckVerdict verdict = CheckVerdict::kInconclusive;
  Pose X_BC_now;
  /// The re-estimate minus the stored X_BC: translation in B (m) and the rotation between them.
  Eigen::Vector3d shift_m = Eigen::Vector3d::Zero();
  double rotation_rad = 0.0;
  /// 1σ of the re-estimate (norms over B's axes).
  double stddev_m = 0.0;
  double stddev_rad = 0.0;
  /// RMS reprojection of the new frames' corners with the stored calibration, and re-estimated.
  double rms_stored_px = 0.0;
  double rms_now_px = 0.0;
  int frames_used = 0;
  int frames_rejected = 0;
};

/// Checks `stored` on the new frames' observations (ObserveFrame or ExtractObservations). Throws
/// what SolveCameraToBase throws (std::invalid_argument with fewer than 3 usable frames).
CalibrationCheck CheckCalibration(const StoredCalibration& stored, const TagConfig& tag,
                                  const std::vector<FrameObservation>& observations,
                                  const std::vector<FrameReport>& rejected, const CheckLimits& limits = {});

/// What a person is told: the shift, the rotation, the limits and the verdict with what to do.
std::string DescribeCheck(const CalibrationCheck& check, const StoredCalibration& stored, const CheckLimits& limits,
                          const std::string& calibration_file);

}  // namespace whirl::calibration
