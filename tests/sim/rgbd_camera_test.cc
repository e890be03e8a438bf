#include "whirl/sim/rgbd_camera.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "whirl/calibration/tag_detector.h"

namespace whirl::sim {
namespace {

calibration::CameraModel D415() {
  calibration::CameraModel c;
  c.fx_px = 615;
  c.fy_px = 615;
  c.cx_px = 321;
  c.cy_px = 238;
  c.distortion = {0.11, -0.22, 0.0008, -0.0006, 0.09};
  return c;
}

twin::RenderShape Box(const Eigen::Vector3d& size, const Eigen::Vector3d& centre_W, std::uint16_t label) {
  twin::RenderShape s;
  s.shape.kind = twin::CollisionShape::Kind::kBox;
  s.shape.size = size;
  s.X_WL.translation() = centre_W;
  s.label = label;
  return s;
}

// The camera at the world origin looking along +z of W (W = C): easy truths.
TEST(RgbdCameraTest, ExactDepthAndLabelsWithoutNoise) {
  const SimulatedRgbdCamera cam(D415(), Pose::Identity());
  RgbdOptions o;
  o.depth_noise = false;
  o.colour_noise_dn = 0;
  const RgbdFrame f = cam.Render({Box({4, 4, 0.1}, {0, 0, 2.05}, 1), Box({0.2, 0.2, 0.2}, {0.3, 0.1, 1.0}, 2)}, {}, o);
  // A wall whose front face is at z = 2 m: every pixel off the small box reads 2000 mm exactly
  // (depth is z, rounded to mm).
  EXPECT_EQ(f.depth_mm.at<std::uint16_t>(20, 20), 2000);
  EXPECT_EQ(f.label.at<std::uint16_t>(20, 20), 1);
  // The small box's front face at z = 0.9 m, centred on the projection of (0.3, 0.1, 0.9).
  const auto uv = cam.camera().Project({0.3, 0.1, 0.9});
  ASSERT_TRUE(uv);
  const int u = static_cast<int>(std::lround(uv->x())), v = static_cast<int>(std::lround(uv->y()));
  EXPECT_EQ(f.label.at<std::uint16_t>(v, u), 2);
  EXPECT_EQ(f.depth_mm.at<std::uint16_t>(v, u), 900);
}

TEST(RgbdCameraTest, DistortionMatchesTheCameraModel) {
  // A small sphere near the image corner (where distortion is largest) lands where
  // CameraModel::Project puts its centre: the label blob's centroid within 0.5 px.
  const SimulatedRgbdCamera cam(D415(), Pose::Identity());
  RgbdOptions o;
  o.depth_noise = false;
  const Eigen::Vector3d p(-0.66, -0.46, 1.5);
  twin::RenderShape s;
  s.shape.kind = twin::CollisionShape::Kind::kSphere;
  s.shape.size = {0.03, 0, 0};
  s.X_WL.translation() = p;
  s.label = 7;
  const RgbdFrame f = cam.Render({s}, {}, o);
  double su = 0, sv = 0;
  int n = 0;
  for (int v = 0; v < f.label.rows; ++v)
    for (int u = 0; u < f.label.cols; ++u)
      if (f.label.at<std::uint16_t>(v, u) == 7) {
        su += u;
        sv += v;
        ++n;
      }
  ASSERT_GT(n, 20);
  const auto uv = cam.camera().Project(p);
  // The projected disc of a sphere is centred on the centre's projection to first order; at this
  // size (12 px radius) the perspective offset is below 0.1 px.
  EXPECT_NEAR(su / n, uv->x(), 0.5);
  EXPECT_NEAR(sv / n, uv->y(), 0.5);
}

TEST(RgbdCameraTest, HiddenLabelsAreNotDrawn) {
  const SimulatedRgbdCamera cam(D415(), Pose::Identity());
  RgbdOptions o;
  o.depth_noise = false;
  o.hidden_labels = {2};
  const RgbdFrame f = cam.Render({Box({4, 4, 0.1}, {0, 0, 2.05}, 1), Box({1, 1, 0.2}, {0, 0, 1.0}, 2)}, {}, o);
  EXPECT_EQ(f.label.at<std::uint16_t>(238, 321), 1);
  EXPECT_EQ(f.depth_mm.at<std::uint16_t>(238, 321), 2000);
}

TEST(RgbdCameraTest, DepthNoiseFollowsTheD415Model) {
  const SimulatedRgbdCamera cam(D415(), Pose::Identity());
  RgbdOptions o;
  o.seed = 3;
  const RgbdFrame f = cam.Render({Box({6, 6, 0.1}, {0, 0, 2.55}, 1)}, {}, o);
  double sum = 0, sq = 0;
  int n = 0, zeros = 0;
  for (int v = 100; v < 380; ++v)
    for (int u = 100; u < 540; ++u) {
      const double z = f.depth_mm.at<std::uint16_t>(v, u);
      if (z == 0) {
        ++zeros;
        continue;
      }
      sum += z;
      sq += z * z;
      ++n;
    }
  const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
  const double model_mm = 1000 * o.noise.SigmaM(2.5, 615);  // 9.2 mm at 2.5 m
  // 120k samples: the sample standard deviation is within 1 % of sigma; mm rounding adds 0.3 mm
  // in quadrature. 5 % tolerance.
  EXPECT_NEAR(sd, std::hypot(model_mm, 1 / std::sqrt(12.0)), 0.05 * model_mm);
  EXPECT_NEAR(mean, 2500, 0.2);
  EXPECT_NEAR(static_cast<double>(zeros) / (n + zeros), o.dropout_fraction, 0.003);
  // The left invalid band of the D400 aligned depth.
  EXPECT_EQ(f.depth_mm.at<std::uint16_t>(240, 10), 0);
}

TEST(RgbdCameraTest, RenderedTagsAreDetected) {
  const SimulatedRgbdCamera cam(D415(), Pose::Identity());
  RenderTag tag;
  tag.size_m = 0.1;
  tag.id = 3;
  tag.X_WT.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix();
  tag.X_WT.translation() = Eigen::Vector3d(0.1, -0.05, 1.2);
  tag.label = 9;
  RgbdOptions o;
  o.depth_noise = false;
  const RgbdFrame f = cam.Render({Box({4, 4, 0.1}, {0, 0, 2.05}, 1)}, {tag}, o);
  calibration::TagDetector detector;
  const auto dets = detector.Detect(f.colour_bgr);
  ASSERT_EQ(dets.size(), 1u);
  EXPECT_EQ(dets[0].id, 3);
  const auto corners_T = calibration::TagCornersInT(0.1);
  for (int k = 0; k < 4; ++k) {
    const auto uv = cam.camera().Project(tag.X_WT * corners_T[k]);
    // 4x4 supersampled cells, then nearest-sample lens mapping (up to half a pixel) and a 0.5 px
    // blur: corners within 0.5 px.
    EXPECT_LT((dets[0].corners_px[k] - *uv).norm(), 0.5) << "corner " << k;
  }
}

TEST(RgbdCameraTest, RendersTheStretch) {
  const twin::RobotModel robot =
      twin::RobotModel::LoadUrdf(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/stretch/stretch.urdf");
  Pose X_WC = Pose::Identity();
  // 2 m in front of the robot (+x of B), looking back at it.
  X_WC.linear() << 0, 0, -1, 1, 0, 0, 0, -1, 0;
  X_WC.translation() = Eigen::Vector3d(2.0, 0.0, 0.8);
  const SimulatedRgbdCamera cam(D415(), X_WC);
  const RgbdFrame f = cam.Render(twin::ShapesOf(robot, robot.ZeroPositions(), Pose::Identity(), 5, {200, 120, 60}), {});
  EXPECT_GT(cv::countNonZero(f.label == 5), 2000);
}

}  // namespace
}  // namespace whirl::sim
