#include "whirl/common/pose.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/SVD>

namespace whirl {

Pose MakePose(const Eigen::Vector3d& translation, const Eigen::Vector4d& quaternion_xyzw,
              const std::string& where) {
  if (!translation.allFinite()) {
    throw std::invalid_argument(where + ": translation has a non-finite number");
  }
  if (!quaternion_xyzw.allFinite()) {
    throw std::invalid_argument(where + ": quaternion_xyzw has a non-finite number");
  }
  const double norm = quaternion_xyzw.norm();
  if (std::abs(norm - 1.0) > 1e-3) {
    std::ostringstream msg;
    msg << where << ": quaternion_xyzw is not a unit quaternion (norm " << norm << ")";
    throw std::invalid_argument(msg.str());
  }
  const Eigen::Quaterniond q(quaternion_xyzw[3], quaternion_xyzw[0], quaternion_xyzw[1],
                             quaternion_xyzw[2]);
  Pose X = Pose::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = translation;
  return X;
}

Eigen::Vector4d QuaternionXyzw(const Pose& X) {
  Eigen::Quaterniond q(X.rotation());
  if (q.w() < 0) q.coeffs() *= -1.0;
  return {q.x(), q.y(), q.z(), q.w()};
}

Eigen::Matrix3d RotationExp(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

double RotationAngleBetween(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
  return Eigen::AngleAxisd(R_a.transpose() * R_b).angle();
}

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace whirl
