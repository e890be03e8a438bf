#include "whirl/sim/kitchen_view.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "source_dir.h"
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "whirl/sim/human_demo.h"

namespace whirl::sim {
namespace {

namespace fs = std::filesystem;

using whirl::testing::kSource;

TEST(SimViewTest, ScaledCameraProjectsToScaledPixels) {
  const Task task = LoadTaskYaml(kSource / "assets/tasks/drawer_a.yaml");
  const calibration::CameraModel half = twin::ScaledCamera(task.camera, 0.5);
  EXPECT_EQ(half.width_px, task.camera.width_px / 2);
  EXPECT_EQ(half.height_px, task.camera.height_px / 2);
  // A point seen by both: its pixel in the half-size image is the full-size pixel's area centre
  // halved, (u + 0.5) / 2 - 0.5, up to rounding of nothing (the sizes divide exactly): 1e-9 px.
  const Eigen::Vector3d p_C(0.2, -0.1, 1.3);
  const auto full = task.camera.Project(p_C);
  const auto small = half.Project(p_C);
  ASSERT_TRUE(full && small);
  EXPECT_NEAR(small->x(), (full->x() + 0.5) * 0.5 - 0.5, 1e-9);
  EXPECT_NEAR(small->y(), (full->y() + 0.5) * 0.5 - 0.5, 1e-9);
  EXPECT_THROW(twin::ScaledCamera(task.camera, 0.0), std::invalid_argument);
  EXPECT_THROW(twin::ScaledCamera(task.camera, 0.005), std::invalid_argument);
}

TEST(SimViewTest, RendersTheObjectTheRobotAndTheFloorWithTheirLabels) {
  const Task task = LoadTaskYaml(kSource / "assets/tasks/drawer_a.yaml");
  const twin::RobotModel robot = twin::RobotModel::LoadUrdf(task.robot_urdf);
  const SimKitchenView view(task, robot, 0.5);
  const Eigen::VectorXd q = StartPositions(task, robot);
  RgbdOptions o;
  o.depth_noise = false;
  const RgbdFrame with = view.Render(KitchenPositions(task, task.object_start), &q, o);
  const RgbdFrame without = view.Render(KitchenPositions(task, task.object_start), nullptr, o);
  auto count = [](const cv::Mat& label, std::uint16_t l) { return cv::countNonZero(label == l); };
  EXPECT_GT(count(with.label, kLabelRobot), 100);
  EXPECT_EQ(count(without.label, kLabelRobot), 0);
  EXPECT_GT(count(with.label, kLabelObject), 100);
  EXPECT_GT(count(with.label, kLabelKitchen), 100);
  EXPECT_GT(count(with.label, kLabelFloor), 100);
  // The drawer's handle (object label) is where the camera projects it.
  const Pose X_CW = (task.X_WB * task.X_BC).inverse();
  const auto uv = view.camera().Project(X_CW * HandlePose_W(task, task.object_start).translation());
  ASSERT_TRUE(uv);
  EXPECT_EQ(with.label.at<std::uint16_t>(static_cast<int>(std::lround(uv->y())), static_cast<int>(std::lround(uv->x()))),
            kLabelObject);
}

// The demonstration's camera and the robot's draw the same kitchen in the same colours: away from
// the hand, frame 0 of a demonstration (the object still at its start) and the robot's view of the
// kitchen without the robot differ only by the sensor noise. Each pixel carries N(0, 2 DN) per
// channel, so the mean absolute difference of two is about 2.3 DN (less after the 0.5 px blur);
// 4 DN fails a palette of its own (the demonstration's own one differed by 7-14 DN a channel,
// averaged over these pixels, the floor and the wall included).
TEST(SimViewTest, TheDemonstrationSeesTheKitchenAsTheRobotsCameraDoes) {
  for (const char* name : {"drawer_b", "door_a", "dishwasher_c"}) {
    SCOPED_TRACE(name);
    const Task task = LoadTaskYaml(kSource / "assets/tasks" / (std::string(name) + ".yaml"));
    const twin::RobotModel robot = twin::RobotModel::LoadUrdf(task.robot_urdf);
    const SimKitchenView view(task, robot);
    const RgbdFrame kitchen = view.Render(KitchenPositions(task, task.object_start), nullptr, RgbdOptions{});
    const SimulatedHumanDemo demo(task, SimHumanOptions{});
    const RgbdFrame human = demo.Frame(0).rgbd;
    ASSERT_EQ(human.colour_bgr.size(), kitchen.colour_bgr.size());
    // Away from the hand and its forearm (3 px more, for the blur), where both see the same body.
    cv::Mat hand = (human.label == kLabelHand) | (human.label == kLabelOtherHand);
    cv::dilate(hand, hand, cv::Mat(), cv::Point(-1, -1), 3);
    const cv::Mat same = (human.label == kitchen.label) & ~hand & (kitchen.label != 0);
    ASSERT_GT(cv::countNonZero(same), human.label.total() / 2);
    cv::Mat difference;
    cv::absdiff(human.colour_bgr, kitchen.colour_bgr, difference);
    const cv::Scalar mean = cv::mean(difference, same);
    for (int c = 0; c < 3; ++c) EXPECT_LT(mean[c], 4.0) << "channel " << c;
  }
}

TEST(SimViewTest, SceneHoldsTheKitchenNotTheRobot) {
  const Task task = LoadTaskYaml(kSource / "assets/tasks/drawer_a.yaml");
  const twin::RobotModel robot = twin::RobotModel::LoadUrdf(task.robot_urdf);
  const twin::Scene scene = SimScene(task, robot, task.X_BC, {}, 3);
  ASSERT_GT(scene.obstacles().size(), 100u);
  // The drawer front lies 3.5 cm behind the handle's grasp point (kitchens-and-tasks.md): an
  // obstacle within 2 voxels (4 cm) of the point 3.5 cm behind the handle.
  const Eigen::Vector3d front_W = HandlePose_W(task, task.object_start).translation() - Eigen::Vector3d(0, 0.035, 0);
  EXPECT_LT(scene.DistanceLowerBound(task.X_WB.inverse() * front_W), 0.04);
  // The robot was self-filtered: nothing within 3 cm of the grasp centre at the start posture.
  const std::vector<Pose> X_BL = robot.ForwardKinematics(StartPositions(task, robot));
  const Eigen::Vector3d gripper_B = X_BL[robot.LinkIndex("link_gripper")].translation();
  EXPECT_GT(scene.DistanceLowerBound(gripper_B), 0.03);
}

}  // namespace
}  // namespace whirl::sim
