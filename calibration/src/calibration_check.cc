#include "whirl/calibration/calibration_check.h"

#include <cmath>
#include <cstdio>

#include "whirl/calibration/tag_detector.h"

namespace whirl::calibration {

const char* ToString(CheckVerdict verdict) {
  switch (verdict) {
    case CheckVerdict::kHolds: return "holds";
    case CheckVerdict::kMoved: return "moved";
    case CheckVerdict::kInconclusive: return "inconclusive";
  }
  return "?";
}

namespace {

// RMS of the observed corners against their projection through the stored calibration.
double StoredRms(const StoredCalibration& stored, const TagConfig& tag, const std::vector<FrameObservation>& obs) {
  const auto corners_T = TagCornersInT(tag.size_m);
  double sum = 0;
  int count = 0;
  for (const FrameObservation& o : obs) {
    for (int k = 0; k < 4; ++k) {
      const auto uv = stored.camera.Project(stored.X_BC.inverse() * o.X_BM * stored.X_MT * corners_T[k]);
      if (uv) {
        sum += (*uv - o.corners_px[k]).squaredNorm();
        ++count;
      }
    }
  }
  return count ? std::sqrt(sum / count) : NAN;
}

}  // namespace

CalibrationCheck CheckCalibration(const StoredCalibration& stored, const TagConfig& tag,
                                  const std::vector<FrameObservation>& observations,
                                  const std::vector<FrameReport>& rejected, const CheckLimits& limits) {
  SolverOptions options;
  options.initial_X_BC = stored.X_BC;
  options.initial_X_MT = stored.X_MT;
  options.fix_X_MT = true;
  options.min_frames = 3;
  // The stored intrinsics are the calibrated ones.
  const CalibrationResult now = SolveCameraToBase(stored.camera, tag, observations, rejected, options);
  CalibrationCheck c;
  c.X_BC_now = now.X_BC;
  c.shift_m = now.X_BC.translation() - stored.X_BC.translation();
  c.rotation_rad = RotationAngleBetween(now.X_BC.linear(), stored.X_BC.linear());
  c.stddev_m = now.stddev_translation_m.norm();
  c.stddev_rad = now.stddev_rotation_rad.norm();
  c.rms_stored_px = StoredRms(stored, tag, observations);
  c.rms_now_px = now.rms_reprojection_px;
  c.frames_used = now.frames_used;
  c.frames_rejected = now.frames_rejected;
  if (c.shift_m.norm() > limits.max_translation_m || c.rotation_rad > limits.max_rotation_rad) {
    c.verdict = CheckVerdict::kMoved;
  } else if (2.0 * c.stddev_m > limits.max_translation_m || 2.0 * c.stddev_rad > limits.max_rotation_rad) {
    c.verdict = CheckVerdict::kInconclusive;
  } else {
    c.verdict = CheckVerdict::kHolds;
  }
  return c;
}

std::string DescribeCheck(const CalibrationCheck& c, const StoredCalibration& stored, const CheckLimits& limits,
                          const std::string& calibration_file) {
  constexpr double kDeg = 180.0 / M_PI;
  char buf[1024];
  int n = std::snprintf(buf, sizeof(buf),
                        "%d frames used, %d rejected; RMS reprojection with the stored calibration %.3f px (at "
                        "calibration %.3f px), re-estimated %.3f px\n"
                        "camera moved by [%.2f, %.2f, %.2f] mm (|%.2f| mm, 1σ of this estimate %.2f mm) and %.3f deg "
                        "(limits %.1f mm, %.2f deg)\n",
                        c.frames_used, c.frames_rejected, c.rms_stored_px, stored.rms_reprojection_px, c.rms_now_px,
                        c.shift_m.x() * 1e3, c.shift_m.y() * 1e3, c.shift_m.z() * 1e3, c.shift_m.norm() * 1e3,
                        c.stddev_m * 1e3, c.rotation_rad * kDeg, limits.max_translation_m * 1e3,
                        limits.max_rotation_rad * kDeg);
  std::string out(buf, static_cast<std::size_t>(std::max(0, std::min<int>(n, sizeof(buf) - 1))));
  switch (c.verdict) {
    case CheckVerdict::kMoved:
      out += "FAILED: the camera has moved since " + calibration_file + "; calibrate again (whirl calibrate solve)\n";
      break;
    case CheckVerdict::kInconclusive:
      std::snprintf(buf, sizeof(buf),
                    "INCONCLUSIVE: these frames measure the camera to %.1f mm / %.2f deg (2σ), not finer than the "
                    "limits; record more poses spread over the workspace\n",
                    2e3 * c.stddev_m, 2.0 * c.stddev_rad * kDeg);
      out += buf;
      break;
    case CheckVerdict::kHolds:
      out += "OK: the calibration still holds\n";
      break;
  }
  return out;
}

}  // namespace whirl::calibration
