#pragma once
/// @file Rigid poses and rotations in Drake's monogram notation: `X_AB` is the pose of frame B in
/// frame A, so `p_A = X_AB * p_B`. Quaternions are written `[x, y, z, w]` in files.

#include <string>

#include <Eigen/Geometry>

namespace whirl {

/// A rigid transform X_AB (rotation R_AB, translation p_AB in metres).
using Pose = Eigen::Isometry3d;

/// X_AB from a translation (m) and a unit quaternion. Throws std::invalid_argument naming `where`
/// when a number is not finite or the quaternion's norm is off 1 by more than 1e-3.
Pose MakePose(const Eigen::Vector3d& translation, const Eigen::Vector4d& quaternion_xyzw,
              const std::string& where);

/// The quaternion of a pose, as [x, y, z, w] with w >= 0.
Eigen::Vector4d QuaternionXyzw(const Pose& X);

/// SO(3) exponential: the rotation by |w| rad about w / |w|.
Eigen::Matrix3d RotationExp(const Eigen::Vector3d& w);

/// SO(3) logarithm: the rotation vector (rad) of R.
Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R);

/// The angle (rad) of R_a^T R_b.
double RotationAngleBetween(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b);

/// The nearest rotation (Frobenius) to a 3x3 matrix.
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M);

}  // namespace whirl
