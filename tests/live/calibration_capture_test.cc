// PlanCalibrationPoses: the poses of a live calibration capture (the capture itself runs against
// `whirl sim serve` in tests/live/live_session.py).

#include "whirl/live/calibration_capture.h"

#include <filesystem>

#include <gtest/gtest.h>

namespace whirl::live {
namespace {

const twin::RobotModel& Stretch() {
  static const twin::RobotModel model =
      twin::RobotModel::LoadUrdf(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/stretch/stretch.urdf");
  return model;
}

Eigen::VectorXd Home() {
  const twin::RobotModel& m = Stretch();
  Eigen::VectorXd q = m.ZeroPositions();
  q[m.joints()[m.JointIndex("joint_lift")].q_index] = 0.7;
  q[m.joints()[m.JointIndex("joint_arm")].q_index] = 0.05;  // near the arm's lower limit
  return q;
}

int Q(const char* joint) { return Stretch().joints()[Stretch().JointIndex(joint)].q_index; }

TEST(PlanCalibrationPoses, EveryPoseIsWithinTheJointsLimits) {
  for (const Eigen::VectorXd& q : PlanCalibrationPoses(Stretch(), Home(), 200, 3)) {
    for (const twin::Joint& j : Stretch().joints()) {
      if (j.q_index < 0) continue;
      EXPECT_GE(q[j.q_index], j.lower) << j.name;
      EXPECT_LE(q[j.q_index], j.upper) << j.name;
    }
  }
}

TEST(PlanCalibrationPoses, TheWristsThreeRotationsTheLiftAndTheBaseAllVary) {
  const auto poses = PlanCalibrationPoses(Stretch(), Home(), 40, 0);
  for (const auto& [joint, half] : std::vector<std::pair<const char*, double>>{
           {"joint_wrist_yaw", 0.6}, {"joint_wrist_pitch", 0.35}, {"joint_wrist_roll", 0.6},
           {"joint_lift", 0.10}, {"rotate_mobile_base", 0.12}, {"translate_mobile_base", 0.05}}) {
    double lo = 1e9, hi = -1e9;
    for (const Eigen::VectorXd& q : poses) {
      lo = std::min(lo, q[Q(joint)] - Home()[Q(joint)]);
      hi = std::max(hi, q[Q(joint)] - Home()[Q(joint)]);
    }
    EXPECT_LT(lo, -0.6 * half) << joint;  // 40 uniform draws reach well into both sides
    EXPECT_GT(hi, 0.6 * half) << joint;
    EXPECT_GE(lo, -half - 1e-12) << joint;
    EXPECT_LE(hi, half + 1e-12) << joint;
  }
}

TEST(PlanCalibrationPoses, TheSameSeedGivesTheSamePosesAndAnotherOtherPoses) {
  const auto a = PlanCalibrationPoses(Stretch(), Home(), 10, 7);
  const auto b = PlanCalibrationPoses(Stretch(), Home(), 10, 7);
  const auto c = PlanCalibrationPoses(Stretch(), Home(), 10, 8);
  ASSERT_EQ(a.size(), 10u);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]);
  EXPECT_NE(a[0], c[0]);
}

TEST(PlanCalibrationPoses, TheArmNearItsLimitIsHeldInsideIt) {
  const twin::Joint& arm = Stretch().joints()[Stretch().JointIndex("joint_arm")];
  int at_margin = 0;
  for (const Eigen::VectorXd& q : PlanCalibrationPoses(Stretch(), Home(), 100, 1)) {
    at_margin += std::abs(q[arm.q_index] - (arm.lower + 0.01)) < 1e-12;
  }
  EXPECT_GT(at_margin, 10);  // home 0.05 m, spread 0.08 m: draws below 0.01 m are held at it
}

TEST(CalibrationCaptureOptions, ATagWithoutSizeOrMountIsInvalid) {
  CalibrationCaptureOptions o;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  o.tag.size_m = 0.05;
  o.tag.mount_link = "link_gripper";
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.max_poses = 3;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_poses"), std::string::npos);
}

}  // namespace
}  // namespace whirl::live
