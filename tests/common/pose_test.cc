#include "whirl/common/pose.h"

#include <random>

#include <gtest/gtest.h>

namespace whirl {
namespace {

TEST(PoseTest, ExpLogRoundTrip) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d w = 3.0 * Eigen::Vector3d(U(rng), U(rng), U(rng)) / std::sqrt(3.0);
    const Eigen::Matrix3d R = RotationExp(w);
    // Rotation matrices: orthonormal with determinant 1, to double precision.
    EXPECT_NEAR((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_NEAR((RotationLog(R) - w).norm(), 0.0, 1e-9);
  }
}

TEST(PoseTest, PoseTimesInverseIsIdentity) {
  const Pose X = MakePose({0.1, -0.2, 0.3}, Eigen::Vector4d(0.1, 0.2, 0.3, 0.9).normalized(), "t");
  EXPECT_TRUE((X * X.inverse()).isApprox(Pose::Identity(), 1e-12));
  const Eigen::Vector4d q = QuaternionXyzw(X);
  EXPECT_NEAR((q - Eigen::Vector4d(0.1, 0.2, 0.3, 0.9).normalized()).norm(), 0.0, 1e-12);
}

TEST(PoseTest, RejectsBadQuaternions) {
  EXPECT_THROW(MakePose({0, 0, 0}, {0, 0, 0, 2}, "here"), std::invalid_argument);
  EXPECT_THROW(MakePose({0, 0, 0}, {0, 0, NAN, 1}, "here"), std::invalid_argument);
  EXPECT_THROW(MakePose({0, NAN, 0}, {0, 0, 0, 1}, "here"), std::invalid_argument);
  try {
    MakePose({0, 0, 0}, {0, 0, 0, 1.5}, "samples.jsonl:3");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("samples.jsonl:3"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not a unit quaternion"), std::string::npos);
  }
}

TEST(PoseTest, NearestRotationOfARotationIsItself) {
  const Eigen::Matrix3d R = RotationExp({0.3, -0.2, 1.0});
  EXPECT_NEAR((NearestRotation(R) - R).norm(), 0.0, 1e-12);
  EXPECT_NEAR(NearestRotation(2.0 * R + 1e-3 * Eigen::Matrix3d::Ones()).determinant(), 1.0, 1e-12);
}

}  // namespace
}  // namespace whirl
