#include "whirl/sim/execution_error.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

namespace whirl::sim {
namespace {

struct Fixture {
  twin::RobotModel robot =
      twin::RobotModel::LoadUrdf(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/stretch/stretch.urdf");
  twin::StretchIk ik{robot};
  int lift = Index("joint_lift"), arm = Index("joint_arm"), base = Index("translate_mobile_base");
  int yaw = Index("joint_wrist_yaw");
  int Index(const char* name) const { return robot.joints()[robot.JointIndex(name)].q_index; }
  Eigen::VectorXd Start() const {
    Eigen::VectorXd q = robot.ZeroPositions();
    q[lift] = 0.6;
    q[arm] = 0.0;  // fully in: the error must not take it below its limit
    return q;
  }
  // A drawer pull (as tests/twin/trajectory_test.cc): grasp 25 cm out, pull 20 cm back.
  twin::Trajectory DrawerPull() const {
    const Eigen::VectorXd q = Start();
    const Eigen::Vector3d w_int = ik.GraspOf(q).p_BG + Eigen::Vector3d(0.05, -0.25, 0.1);
    const Eigen::Vector3d mid = w_int + Eigen::Vector3d(0, 0.1, 0);
    const Eigen::Vector3d end = w_int + Eigen::Vector3d(0, 0.2, 0);
    twin::Psi psi;
    psi.v = {w_int.x(), w_int.y(), w_int.z(), mid.x(), mid.y(), mid.z(), end.x(), end.y(), end.z(),
             0.0, 0.0, 0.0, 1.0};
    return twin::MakeTrajectory(robot, ik, q, psi);
  }
  // The step at w_interaction where the gripper closes (the approach's last step).
  static size_t ClosingStep(const twin::Trajectory& t) {
    for (size_t k = 1; k < t.steps.size(); ++k) {
      if (t.steps[k].gripper_closed && !t.steps[k - 1].gripper_closed) return k;
    }
    return 0;
  }
};

TEST(ExecutionErrorTest, DisabledIsTheCommandedTrajectory) {
  const Fixture f;
  const twin::Trajectory t = f.DrawerPull();
  ExecutionErrorOptions o;
  o.enabled = false;
  const twin::Trajectory e = WithExecutionError(f.robot, t, o, 7);
  ASSERT_EQ(e.steps.size(), t.steps.size());
  for (size_t k = 0; k < t.steps.size(); ++k) EXPECT_EQ(e.steps[k].q, t.steps[k].q) << k;
}

TEST(ExecutionErrorTest, MovesEndWithinHalfTheResolutionAndOnlyTheNamedJointsErr) {
  const Fixture f;
  const twin::Trajectory t = f.DrawerPull();
  ASSERT_FALSE(t.ik_failure);
  const ExecutionErrorOptions o;  // lift and arm 2 mm, base 6 mm
  double max_lift = 0, max_arm = 0, max_base = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const twin::Trajectory e = WithExecutionError(f.robot, t, o, seed);
    ASSERT_EQ(e.steps.size(), t.steps.size());
    EXPECT_EQ(e.steps.front().q, t.steps.front().q) << "the first step is where the robot is";
    for (size_t k = 0; k < t.steps.size(); ++k) {
      const Eigen::VectorXd d = e.steps[k].q - t.steps[k].q;
      // Interpolated between two move ends, each within ± half the resolution.
      EXPECT_LE(std::abs(d[f.lift]), 0.001 + 1e-12);
      EXPECT_LE(std::abs(d[f.arm]), 0.001 + 1e-12);
      EXPECT_LE(std::abs(d[f.base]), 0.003 + 1e-12);
      EXPECT_EQ(d[f.yaw], 0.0) << "the wrist is exact";
      EXPECT_GE(e.steps[k].q[f.arm], 0.0) << "clamped to the arm's limit at step " << k;
      EXPECT_EQ(e.steps[k].t_s, t.steps[k].t_s);
      EXPECT_EQ(e.steps[k].gripper_closed, t.steps[k].gripper_closed);
      EXPECT_EQ(e.steps[k].p_BG, t.steps[k].p_BG);
      max_lift = std::max(max_lift, std::abs(d[f.lift]));
      max_arm = std::max(max_arm, std::abs(d[f.arm]));
      max_base = std::max(max_base, std::abs(d[f.base]));
    }
  }
  // Over 20 episodes of 7 moves the largest error comes near the bound: the error is there.
  EXPECT_GT(max_lift, 0.0008);
  EXPECT_GT(max_arm, 0.0008);
  EXPECT_GT(max_base, 0.0024);
}

TEST(ExecutionErrorTest, TheErrorAtTheHandleIsUniformAndSeeded) {
  const Fixture f;
  const twin::Trajectory t = f.DrawerPull();
  const size_t k = Fixture::ClosingStep(t);
  ASSERT_GT(k, 0u);
  const ExecutionErrorOptions o;
  // 400 episodes: the lift's error where the gripper closes is U(-1, 1) mm: mean 0 (σ of the
  // mean 0.029 mm; 4σ), standard deviation 1/√3 = 0.577 mm (its σ over 400 ≈ 0.013 mm; 4σ).
  const int n = 400;
  double sum = 0, sum2 = 0;
  for (int seed = 0; seed < n; ++seed) {
    const double d = WithExecutionError(f.robot, t, o, seed).steps[k].q[f.lift] - t.steps[k].q[f.lift];
    sum += d;
    sum2 += d * d;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * 0.000029);
  EXPECT_NEAR(sd, 0.001 / std::sqrt(3.0), 4 * 0.000013);
  // The same seed repeats the episode exactly; another seed or options seed differs.
  const twin::Trajectory a = WithExecutionError(f.robot, t, o, 3), b = WithExecutionError(f.robot, t, o, 3);
  EXPECT_EQ(a.steps[k].q, b.steps[k].q);
  EXPECT_NE(a.steps[k].q, WithExecutionError(f.robot, t, o, 4).steps[k].q);
  ExecutionErrorOptions other = o;
  other.seed = 1;
  EXPECT_NE(a.steps[k].q, WithExecutionError(f.robot, t, other, 3).steps[k].q);
}

TEST(ExecutionErrorTest, TheGripperClosingKeepsTheErrorAndTheMoveEndsAtTheWaypoints) {
  const Fixture f;
  const twin::Trajectory t = f.DrawerPull();
  const size_t k = Fixture::ClosingStep(t);
  ASSERT_GT(k, 0u);
  ASSERT_EQ(t.steps[k].q, t.steps[k - 1].q) << "the closing is a step without motion";
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const twin::Trajectory e = WithExecutionError(f.robot, t, ExecutionErrorOptions{}, seed);
    // The arm stands still while the gripper closes: the error does not change.
    EXPECT_LT((e.steps[k].q - e.steps[k - 1].q).norm(), 1e-12) << seed;
  }
  // The error is redrawn at w_mid, and changes gradually along the move there from
  // w_interaction.
  const twin::Trajectory e = WithExecutionError(f.robot, t, ExecutionErrorOptions{}, 1);
  size_t mid = 0;
  for (size_t i = 0; i < t.steps.size(); ++i) {
    if ((t.steps[i].p_BG - t.waypoints[2]).norm() < 1e-6) mid = i;
  }
  ASSERT_GT(mid, k);
  const double at_mid = e.steps[mid].q[f.lift] - t.steps[mid].q[f.lift];
  const double at_closing = e.steps[k].q[f.lift] - t.steps[k].q[f.lift];
  EXPECT_NE(at_mid, at_closing);
  for (size_t i = k + 1; i <= mid; ++i) {
    const double d0 = e.steps[i - 1].q[f.lift] - t.steps[i - 1].q[f.lift];
    const double d1 = e.steps[i].q[f.lift] - t.steps[i].q[f.lift];
    // 10 steps of 1 cm from w_interaction to w_mid: about a tenth of the change per step, at
    // most a tenth of the 2 mm range (0.25 mm allows steps of unequal joint motion).
    EXPECT_LE(std::abs(d1 - d0), 0.00025) << i;
  }
}

TEST(ExecutionErrorTest, InvalidOptionsAreRefusedByName) {
  const Fixture f;
  ExecutionErrorOptions o;
  o.resolution["joint_lift"] = -0.001;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("joint_lift"), std::string::npos) << why;
  EXPECT_THROW(WithExecutionError(f.robot, f.DrawerPull(), o, 0), std::invalid_argument);
}

}  // namespace
}  // namespace whirl::sim
