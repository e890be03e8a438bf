#include "whirl/calibration/floor.h"

#include <gtest/gtest.h>

#include "views.h"

namespace whirl::calibration {
namespace {

TEST(FloorTest, FindsTheFloorNotTheCounterTop) {
  sim::CalibrationViewOptions o = whirl::testing::DrawnSetUp(0, 0);
  o.poses = 3;
  o.setup->depth_scale_error_stddev = 0.0;
  const sim::CalibrationViews ds = whirl::testing::RenderViews(o);
  const Eigen::Vector3d up_C = ds.X_BC.linear().transpose() * Eigen::Vector3d::UnitZ();
  for (const sim::CalibrationView& f : ds.frames) {
    const auto floor = FindFloor(ds.camera, f.depth_mm, 0.001, up_C, {}, 1);
    ASSERT_TRUE(floor);
    // The counter top (0.9 m) is also horizontal; the floor is the camera's full height below.
    // D415 noise at 1.5-3 m averaged over ~5000 points, and the walls meeting the floor inside
    // the inlier band, leave about 1 mm and 0.1 degree of bias: tolerances 3 mm and 0.3 degree.
    EXPECT_NEAR(floor->d_m, ds.X_BC.translation().z(), 0.003);
    const Eigen::Vector3d n_B = ds.X_BC.linear() * floor->n_C;
    EXPECT_LT(std::acos(n_B.z()), 0.3 * M_PI / 180);
    EXPECT_GT(floor->inliers, 2000);
    EXPECT_LE(floor->points_C.size(), 200u);
  }
}

TEST(FloorTest, NoFloorInAnEmptyFrame) {
  const CameraModel cam;
  const cv::Mat depth = cv::Mat::zeros(480, 640, CV_16UC1);
  EXPECT_FALSE(FindFloor(cam, depth, 0.001, {0, -1, 0}, {}, 1));
  EXPECT_THROW(FindFloor(cam, cv::Mat::zeros(480, 640, CV_32FC1), 0.001, {0, -1, 0}, {}, 1),
               std::invalid_argument);
}

}  // namespace
}  // namespace whirl::calibration
