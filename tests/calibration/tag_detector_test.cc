#include "whirl/calibration/tag_detector.h"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "whirl/sim/tag_image.h"

namespace whirl::calibration {
namespace {

CameraModel DistortedCamera() {
  CameraModel c;
  c.distortion = {0.1, -0.2, 0.001, -0.001, 0.05};
  return c;
}

struct Rendered {
  cv::Mat image;
  std::array<Eigen::Vector2d, 4> corners_px;
  Pose X_CT;
};

Rendered RenderRandomTag(const CameraModel& cam, TagFamily family, int id, double size_m,
                         std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  Rendered r;
  r.X_CT = Pose::Identity();
  r.X_CT.linear() = RotationExp({0.6 * U(rng), 0.6 * U(rng), 3.0 * U(rng)});
  r.X_CT.translation() = Eigen::Vector3d(0.3 * U(rng), 0.2 * U(rng), 1.3 + 0.5 * U(rng));
  const auto corners_T = TagCornersInT(size_m);
  for (int k = 0; k < 4; ++k) r.corners_px[k] = *cam.Project(r.X_CT * corners_T[k]);
  r.image = cv::Mat(cam.height_px, cam.width_px, CV_8UC1, cv::Scalar(128));
  sim::RenderTagImage(cam, family, id, r.corners_px, r.image);
  return r;
}

// Corner accuracy on rendered tags without noise, both families. The renderer puts the black
// square's corners exactly at `corners_px` (OpenCV convention); the detector must agree, which also
// checks the half-pixel shift between apriltag's and OpenCV's conventions (a wrong shift alone
// gives 0.71 px RMS).
class RenderedCornerError : public ::testing::TestWithParam<TagFamily> {};

TEST_P(RenderedCornerError, BelowThreeTenthsPixelRms) {
  const CameraModel cam = DistortedCamera();
  TagDetectorOptions options;
  options.family = GetParam();
  TagDetector detector(options);
  std::mt19937_64 rng(7);
  double sum_sq = 0;
  Eigen::Vector2d bias = Eigen::Vector2d::Zero();
  int corners = 0, found = 0;
  constexpr int kTrials = 40;
  for (int t = 0; t < kTrials; ++t) {
    const Rendered r = RenderRandomTag(cam, GetParam(), 5, 0.10, rng);
    const auto dets = detector.Detect(r.image);
    if (dets.size() != 1) continue;
    ++found;
    EXPECT_EQ(dets[0].id, 5);
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d e = dets[0].corners_px[k] - r.corners_px[k];
      sum_sq += e.squaredNorm();
      bias += e;
      ++corners;
    }
  }
  EXPECT_GE(found, kTrials - 2);  // clean renders at 0.8-1.8 m: all but the odd grazing one
  const double rms = std::sqrt(sum_sq / corners);
  EXPECT_LT(rms, 0.3) << "RMS corner error " << rms << " px";
  EXPECT_LT((bias / corners).norm(), 0.05) << "mean corner offset " << (bias / corners).transpose();
}

INSTANTIATE_TEST_SUITE_P(Families, RenderedCornerError,
                         ::testing::Values(TagFamily::kTag36h11, TagFamily::kTagStandard41h12));

TEST(TagDetectorTest, PoseFromCornersMatchesTruth) {
  const CameraModel cam = DistortedCamera();
  TagDetector detector;
  std::mt19937_64 rng(11);
  for (int t = 0; t < 10; ++t) {
    const Rendered r = RenderRandomTag(cam, TagFamily::kTag36h11, 0, 0.10, rng);
    const auto dets = detector.Detect(r.image);
    ASSERT_EQ(dets.size(), 1u);
    const TagPoseEstimate est = EstimateTagPose(cam, dets[0], 0.10);
    // 0.1 px corner error on a ~50 px tag at ~1.3 m: a few mm along the optical axis, ~1 degree.
    EXPECT_LT((est.X_CT.translation() - r.X_CT.translation()).norm(), 0.02);
    EXPECT_LT(RotationAngleBetween(est.X_CT.linear(), r.X_CT.linear()), 0.05);
    EXPECT_LE(est.rms_px, est.rms_alternative_px);
  }
}

TEST(TagDetectorTest, FrontoParallelTagIsAmbiguousTiltedIsNot) {
  // The planar two-fold ambiguity: seen face-on from afar, the tag's mirror pose explains the
  // corners equally well; tilted by 40 degrees and close, it does not.
  const CameraModel cam;
  TagDetection det;
  const auto corners_T = TagCornersInT(0.05);
  Pose far = Pose::Identity();
  far.translation() = Eigen::Vector3d(0, 0, 3.0);
  for (int k = 0; k < 4; ++k) det.corners_px[k] = *cam.Project(far * corners_T[k]);
  EXPECT_TRUE(EstimateTagPose(cam, det, 0.05).ambiguous);
  Pose tilted = Pose::Identity();
  tilted.linear() = RotationExp({0.7, 0, 0});
  tilted.translation() = Eigen::Vector3d(0, 0, 0.6);
  for (int k = 0; k < 4; ++k) det.corners_px[k] = *cam.Project(tilted * corners_T[k]);
  const TagPoseEstimate est = EstimateTagPose(cam, det, 0.05);
  EXPECT_FALSE(est.ambiguous);
  EXPECT_LT(RotationAngleBetween(est.X_CT.linear(), tilted.linear()), 1e-6);
}

TEST(TagDetectorTest, EmptyImageAndBadOptionsThrow) {
  TagDetector detector;
  EXPECT_THROW(detector.Detect(cv::Mat()), std::invalid_argument);
  TagDetectorOptions bad;
  bad.decimate = 0.5;
  EXPECT_THROW(TagDetector{bad}, std::invalid_argument);
  EXPECT_THROW(ParseTagFamily("tag25h9"), std::invalid_argument);
}

TEST(TagDetectorTest, NoTagNoDetection) {
  TagDetector detector;
  cv::Mat noise(480, 640, CV_8UC1);
  cv::randu(noise, 0, 255);
  EXPECT_TRUE(detector.Detect(noise).empty());
}

}  // namespace
}  // namespace whirl::calibration
