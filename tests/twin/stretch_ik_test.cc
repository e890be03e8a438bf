#include "whirl/twin/stretch_ik.h"

#include <filesystem>
#include <random>

#include <gtest/gtest.h>

namespace whirl::twin {
namespace {

RobotModel Stretch() {
  return RobotModel::LoadUrdf(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/stretch/stretch.urdf");
}

Eigen::VectorXd RandomInLimits(const RobotModel& robot, std::mt19937_64& rng) {
  Eigen::VectorXd q = robot.ZeroPositions();
  for (const Joint& j : robot.joints()) {
    if (j.q_index < 0) continue;
    const double lo = std::isfinite(j.lower) ? std::max(j.lower, -3.0) : -M_PI;
    const double hi = std::isfinite(j.upper) ? std::min(j.upper, 3.0) : M_PI;
    for (int k = 0; k < j.num_positions(); ++k) q[j.q_index + k] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

// IK(FK(q)) == q for random in-limit q (a property test; docs/twin.md, "Stretch IK"). The solve is
// a 3x3 linear system: agreement to 1e-9 in m and rad.
TEST(StretchIkTest, InvertsForwardKinematics) {
  const RobotModel robot = Stretch();
  const StretchIk ik(robot);
  std::mt19937_64 rng(17);
  for (int i = 0; i < 500; ++i) {
    const Eigen::VectorXd q = RandomInLimits(robot, rng);
    const GraspTarget target = ik.GraspOf(q);
    Eigen::VectorXd seed = robot.ZeroPositions();
    seed[robot.joints()[robot.JointIndex("rotate_mobile_base")].q_index] =
        q[robot.joints()[robot.JointIndex("rotate_mobile_base")].q_index];
    const IkSolution sol = ik.Solve(target, seed);
    ASSERT_TRUE(sol.solved) << sol.reason;
    EXPECT_TRUE(sol.within_limits) << sol.reason;
    for (const char* name : {"translate_mobile_base", "joint_lift", "joint_arm", "joint_wrist_yaw",
                             "joint_wrist_pitch", "joint_wrist_roll"}) {
      const int k = robot.joints()[robot.JointIndex(name)].q_index;
      EXPECT_NEAR(sol.q[k], q[k], 1e-9) << name;
    }
    EXPECT_NEAR((ik.GraspOf(sol.q).p_BG - target.p_BG).norm(), 0.0, 1e-9);
  }
}

TEST(StretchIkTest, ReportsTheJointOutOfLimits) {
  const RobotModel robot = Stretch();
  const StretchIk ik(robot);
  const Eigen::VectorXd q0 = robot.ZeroPositions();
  GraspTarget far = ik.GraspOf(q0);
  far.p_BG.y() -= 1.5;  // 1.5 m further out than the retracted arm reaches
  const IkSolution sol = ik.Solve(far, q0);
  ASSERT_TRUE(sol.solved);
  EXPECT_FALSE(sol.within_limits);
  EXPECT_EQ(sol.joint, "joint_arm");
  EXPECT_NE(sol.reason.find("joint_arm would be"), std::string::npos) << sol.reason;
  GraspTarget bad = far;
  bad.p_BG.x() = NAN;
  EXPECT_FALSE(ik.Solve(bad, q0).solved);
}

}  // namespace
}  // namespace whirl::twin
