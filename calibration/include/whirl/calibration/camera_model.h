#pragma once
/// @file Pinhole camera with Brown-Conrady distortion (`plumb_bob`: k1, k2, p1, p2, k3), as in ROS
/// `camera_info` and the RealSense SDK. Pixels follow OpenCV's convention: the centre of the
/// top-left pixel is (0, 0). Frame C is the optical frame (z forward, x right, y down).

#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include <Eigen/Core>

namespace whirl::calibration {

/// Intrinsics in the order the solver refines them: fx, fy, cx, cy, k1, k2, p1, p2, k3.
inline constexpr int kNumIntrinsics = 9;

/// Projects p_C (m) to a distorted pixel with intrinsics in the order above. Templated so that
/// Ceres can differentiate through it. Returns false behind the camera (z <= 1e-9).
template <typename T>
bool ProjectWithIntrinsics(const T* intrinsics, const T* p_C, T* uv_px) {
  if (!(p_C[2] > T(1e-9))) return false;
  const T x = p_C[0] / p_C[2];
  const T y = p_C[1] / p_C[2];
  const T k1 = intrinsics[4], k2 = intrinsics[5], p1 = intrinsics[6], p2 = intrinsics[7],
          k3 = intrinsics[8];
  const T r2 = x * x + y * y;
  const T radial = T(1) + r2 * (k1 + r2 * (k2 + r2 * k3));
  const T xd = x * radial + T(2) * p1 * x * y + p2 * (r2 + T(2) * x * x);
  const T yd = y * radial + p1 * (r2 + T(2) * y * y) + T(2) * p2 * x * y;
  uv_px[0] = intrinsics[0] * xd + intrinsics[2];
  uv_px[1] = intrinsics[1] * yd + intrinsics[3];
  return true;
}

struct CameraModel {
  int width_px = 640;
  int height_px = 480;
  double fx_px = 615.0;
  double fy_px = 615.0;
  double cx_px = 319.5;
  double cy_px = 239.5;
  /// plumb_bob: k1, k2, p1, p2, k3.
  std::array<double, 5> distortion{};

  /// True when the model is usable; otherwise writes the reason to `why` (when given).
  bool IsValid(std::string* why) const;

  std::array<double, kNumIntrinsics> Intrinsics() const;
  void SetIntrinsics(const std::array<double, kNumIntrinsics>& intrinsics);

  /// Normalized image coordinates (x/z, y/z) -> distorted normalized coordinates.
  Eigen::Vector2d Distort(const Eigen::Vector2d& xy) const;
  /// Inverse of Distort by Newton iterations (converges to 1e-12 within the image for the
  /// distortion magnitudes of real lenses). Returns nullopt when it does not converge.
  std::optional<Eigen::Vector2d> Undistort(const Eigen::Vector2d& xy_distorted) const;

  /// p_C (m) -> distorted pixel; nullopt behind the camera.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_C) const;
  /// Distorted pixel -> normalized, undistorted coordinates (x/z, y/z).
  std::optional<Eigen::Vector2d> PixelToNormalized(const Eigen::Vector2d& uv_px) const;
  /// Distorted pixel and depth along z (m) -> p_C.
  std::optional<Eigen::Vector3d> Deproject(const Eigen::Vector2d& uv_px, double depth_m) const;
  /// Distorted pixel -> the pixel an ideal (distortion-free) pinhole with the same K would see.
  std::optional<Eigen::Vector2d> UndistortPixel(const Eigen::Vector2d& uv_px) const;
  /// True when the pixel lies inside the image (with a margin in pixels).
  bool InImage(const Eigen::Vector2d& uv_px, double margin_px = 0.0) const;
};

/// Reads a ROS camera_info YAML (`image_width`, `image_height`, `camera_matrix.data` (9),
/// `distortion_model: plumb_bob`, `distortion_coefficients.data` (5)). Throws
/// std::invalid_argument naming the file and the field at fault.
CameraModel LoadCameraYaml(const std::filesystem::path& path);
void SaveCameraYaml(const CameraModel& camera, const std::filesystem::path& path,
                    const std::string& camera_name = "d415_color");

}  // namespace whirl::calibration
