#pragma once
/// @file Finding the floor in a depth frame. The floor is z = 0 in B, so its plane in C fixes the
/// camera's height and tilt (docs/calibration.md, "Method", residual 2).

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "whirl/calibration/camera_model.h"

namespace whirl::calibration {

/// Intel RealSense D400 depth RMS error model (Intel, "Tuning depth cameras for best
/// performance", 2019): sigma_z = z^2 * subpixel / (f * baseline).
struct DepthNoiseModel {
  double subpixel_px = 0.08;  // D415 typical RMS subpixel disparity error
  double baseline_m = 0.055;  // D415 stereo baseline
  double SigmaM(double z_m, double f_px) const { return z_m * z_m * subpixel_px / (f_px * baseline_m); }
};

struct FloorOptions {
  /// Pixel stride when sampling the depth frame.
  int stride_px = 4;
  /// Candidate normals must lie within this angle of the expected up direction.
  double max_tilt_rad = 0.17;
  int min_inliers = 400;
  /// Depth beyond this range (m) is too noisy to help (D415 sigma grows with z^2).
  double max_range_m = 3.0;
  /// How many inlier points are kept for the solver.
  int max_points = 200;
  DepthNoiseModel noise;
  /// 1σ of what does not average out over frames of one fixed camera: floor flatness and the
  /// depth camera's residual scale error after Intel's tare calibration (docs/calibration.md).
  double systematic_height_m = 0.002;
  double systematic_tilt_rad = 0.002;
};

struct FloorObservation {
  /// Plane n_C . p + d_m = 0, n_C unit and pointing up (towards the camera); d_m > 0 is the
  /// camera's height above the floor.
  Eigen::Vector3d n_C;
  double d_m = 0.0;
  int inliers = 0;
  /// A seeded random subset of the inlier points, in C (m).
  std::vector<Eigen::Vector3d> points_C;
};

/// Finds the floor: the lowest large horizontal plane (with respect to `up_C`, the base's +z
/// expressed in C). `depth_m_per_unit` scales the uint16 depth image. Returns nullopt with no
/// such plane.
std::optional<FloorObservation> FindFloor(const CameraModel& camera, const cv::Mat& depth,
                                          double depth_m_per_unit, const Eigen::Vector3d& up_C,
                                          const FloorOptions& options, std::uint64_t seed);

}  // namespace whirl::calibration
