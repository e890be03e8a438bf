#include "whirl/calibration/camera_model.h"
#include "whirl/common/file_io.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <Eigen/LU>
#include <yaml-cpp/yaml.h>

#include "yaml_util.h"

namespace whirl::calibration {

bool CameraModel::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (width_px <= 0 || height_px <= 0) return fail("image size must be positive");
  for (double v : {fx_px, fy_px, cx_px, cy_px}) {
    if (!std::isfinite(v)) return fail("camera matrix has a non-finite entry");
  }
  if (fx_px <= 0 || fy_px <= 0) return fail("focal lengths must be positive");
  for (double d : distortion) {
    if (!std::isfinite(d)) return fail("distortion has a non-finite coefficient");
  }
  return true;
}

std::array<double, kNumIntrinsics> CameraModel::Intrinsics() const {
  return {fx_px,         fy_px,         cx_px,         cy_px,        distortion[0],
          distortion[1], distortion[2], distortion[3], distortion[4]};
}

void CameraModel::SetIntrinsics(const std::array<double, kNumIntrinsics>& k) {
  fx_px = k[0];
  fy_px = k[1];
  cx_px = k[2];
  cy_px = k[3];
  for (int i = 0; i < 5; ++i) distortion[i] = k[4 + i];
}

Eigen::Vector2d CameraModel::Distort(const Eigen::Vector2d& xy) const {
  const auto [k1, k2, p1, p2, k3] = distortion;
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

std::optional<Eigen::Vector2d> CameraModel::Undistort(const Eigen::Vector2d& xy_d) const {
  const auto [k1, k2, p1, p2, k3] = distortion;
  Eigen::Vector2d xy = xy_d;
  for (int iter = 0; iter < 30; ++iter) {
    const double x = xy.x(), y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial_dr2 = k1 + r2 * (2 * k2 + 3 * k3 * r2);
    const Eigen::Vector2d residual = Distort(xy) - xy_d;
    if (residual.squaredNorm() < 1e-26) return xy;
    Eigen::Matrix2d J;
    J(0, 0) = radial + 2 * x * x * dradial_dr2 + 2 * p1 * y + 6 * p2 * x;
    J(0, 1) = 2 * x * y * dradial_dr2 + 2 * p1 * x + 2 * p2 * y;
    J(1, 0) = 2 * x * y * dradial_dr2 + 2 * p1 * x + 2 * p2 * y;
    J(1, 1) = radial + 2 * y * y * dradial_dr2 + 6 * p1 * y + 2 * p2 * x;
    if (std::abs(J.determinant()) < 1e-12) return std::nullopt;
    xy -= J.inverse() * residual;
    if (!xy.allFinite()) return std::nullopt;
  }
  if ((Distort(xy) - xy_d).norm() < 1e-9) return xy;
  return std::nullopt;
}

std::optional<Eigen::Vector2d> CameraModel::Project(const Eigen::Vector3d& p_C) const {
  const auto k = Intrinsics();
  Eigen::Vector2d uv;
  if (!ProjectWithIntrinsics(k.data(), p_C.data(), uv.data())) return std::nullopt;
  return uv;
}

std::optional<Eigen::Vector2d> CameraModel::PixelToNormalized(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d xy_d((uv.x() - cx_px) / fx_px, (uv.y() - cy_px) / fy_px);
  return Undistort(xy_d);
}

std::optional<Eigen::Vector3d> CameraModel::Deproject(const Eigen::Vector2d& uv,
                                                      double depth_m) const {
  const auto xy = PixelToNormalized(uv);
  if (!xy) return std::nullopt;
  return Eigen::Vector3d(xy->x() * depth_m, xy->y() * depth_m, depth_m);
}

std::optional<Eigen::Vector2d> CameraModel::UndistortPixel(const Eigen::Vector2d& uv) const {
  const auto xy = PixelToNormalized(uv);
  if (!xy) return std::nullopt;
  return Eigen::Vector2d(fx_px * xy->x() + cx_px, fy_px * xy->y() + cy_px);
}

bool CameraModel::InImage(const Eigen::Vector2d& uv, double margin_px) const {
  return uv.x() >= -0.5 + margin_px && uv.y() >= -0.5 + margin_px &&
         uv.x() <= width_px - 0.5 - margin_px && uv.y() <= height_px - 0.5 - margin_px;
}

CameraModel LoadCameraYaml(const std::filesystem::path& path) {
  const YAML::Node root = internal::LoadYamlFile(path);
  const std::string file = path.string();
  CameraModel camera;
  camera.width_px = internal::RequireScalar<int>(root, "image_width", file);
  camera.height_px = internal::RequireScalar<int>(root, "image_height", file);
  const auto K = internal::RequireCameraMatrix(root, "camera_matrix", file);
  camera.fx_px = K[0];
  camera.fy_px = K[1];
  camera.cx_px = K[2];
  camera.cy_px = K[3];
  const auto model = internal::RequireScalar<std::string>(root, "distortion_model", file);
  if (model != "plumb_bob") {
    throw std::invalid_argument(file + ": field 'distortion_model' is '" + model +
                                "'; whirl reads 'plumb_bob' (Brown-Conrady, 5 coefficients)");
  }
  const auto D =
      internal::RequireNumbers(root, "distortion_coefficients", file, 5, /*under_data=*/true);
  for (int i = 0; i < 5; ++i) camera.distortion[i] = D[i];
  std::string why;
  if (!camera.IsValid(&why)) throw std::invalid_argument(file + ": " + why);
  return camera;
}

void SaveCameraYaml(const CameraModel& c, const std::filesystem::path& path,
                    const std::string& camera_name) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "image_width" << YAML::Value << c.width_px;
  out << YAML::Key << "image_height" << YAML::Value << c.height_px;
  out << YAML::Key << "camera_name" << YAML::Value << camera_name;
  internal::EmitMatrix(out, "camera_matrix", 3, 3,
                       {c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1});
  out << YAML::Key << "distortion_model" << YAML::Value << "plumb_bob";
  internal::EmitMatrix(out, "distortion_coefficients", 1, 5,
                       {c.distortion.begin(), c.distortion.end()});
  out << YAML::EndMap;
  WriteTextFileAtomically(path, std::string(out.c_str()) + "\n");
}

}  // namespace whirl::calibration
