#include "whirl/twin/trajectory.h"

#include "whirl/twin/screen.h"

#include <filesystem>

#include <gtest/gtest.h>

namespace whirl::twin {
namespace {

struct Fixture {
  RobotModel robot =
      RobotModel::LoadUrdf(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/stretch/stretch.urdf");
  StretchIk ik{robot};
  Eigen::VectorXd q_start = Start();
  Eigen::VectorXd Start() const {
    Eigen::VectorXd q = robot.ZeroPositions();
    q[robot.joints()[robot.JointIndex("joint_lift")].q_index] = 0.6;
    q[robot.joints()[robot.JointIndex("joint_arm")].q_index] = 0.05;
    return q;
  }
  // A drawer pull: grasp at the handle, pull 20 cm towards the robot (+y, since the arm reaches
  // along -y), gripper closed.
  Psi DrawerPull() const {
    const Eigen::Vector3d g = ik.GraspOf(q_start).p_BG;
    const Eigen::Vector3d w_int = g + Eigen::Vector3d(0.05, -0.25, 0.1);
    Psi psi;
    const Eigen::Vector3d mid = w_int + Eigen::Vector3d(0, 0.1, 0);
    const Eigen::Vector3d end = w_int + Eigen::Vector3d(0, 0.2, 0);
    psi.v = {w_int.x(), w_int.y(), w_int.z(), mid.x(), mid.y(), mid.z(), end.x(), end.y(), end.z(),
             0.0, 0.0, 0.0, 1.0};
    return psi;
  }
};

TEST(TrajectoryTest, FollowsTheFourSegmentsOfDesignMd) {
  const Fixture f;
  const Psi psi = f.DrawerPull();
  const Trajectory t = MakeTrajectory(f.robot, f.ik, f.q_start, psi);
  ASSERT_FALSE(t.ik_failure) << *t.ik_failure;
  ASSERT_GT(t.steps.size(), 40u);
  // Starts and ends at the start posture.
  EXPECT_NEAR((t.steps.front().q - f.q_start).norm(), 0.0, 1e-12);
  EXPECT_NEAR((t.steps.back().q - f.q_start).norm(), 0.0, 1e-9);
  // The pre-contact point is 10 cm back from w_interaction along the pointing direction (-y at
  // zero wrist yaw): so at +y of it.
  EXPECT_NEAR((t.waypoints[0] - (psi.w_interaction() + Eigen::Vector3d(0, 0.10, 0))).norm(), 0.0, 1e-6);
  // Segments in order, gripper closed exactly during the interaction (after the closing dwell).
  int last_segment = 1;
  bool reached_contact = false;
  for (size_t i = 1; i < t.steps.size(); ++i) {
    const TrajectoryStep& s = t.steps[i];
    EXPECT_GE(static_cast<int>(s.segment), last_segment);
    last_segment = static_cast<int>(s.segment);
    if (s.segment == Segment::kInteraction) {
      EXPECT_TRUE(s.gripper_closed);
    }
    if (s.segment == Segment::kToPreContact) {
      EXPECT_FALSE(s.gripper_closed);
    }
    reached_contact |= (s.p_BG - psi.w_interaction()).norm() < 1e-9;
    // Step limits: <= 1 cm of grasp-centre motion and <= 2 degrees of revolute motion.
    EXPECT_LE((s.p_BG - t.steps[i - 1].p_BG).norm(), 0.01 + 1e-9) << "step " << i;
    EXPECT_GE(s.t_s, t.steps[i - 1].t_s);
  }
  EXPECT_TRUE(reached_contact);
  // The commanded grasp centre is where FK puts it.
  for (const TrajectoryStep& s : t.steps) {
    EXPECT_NEAR((f.ik.GraspOf(s.q).p_BG - s.p_BG).norm(), 0.0, 1e-9);
  }
  // Timing from the default speeds: the 20 cm pull at <= 0.14 m/s of arm takes >= 1.4 s.
  double pull_time = 0;
  for (size_t i = 1; i < t.steps.size(); ++i) {
    if (t.steps[i].segment == Segment::kInteraction) pull_time += t.steps[i].t_s - t.steps[i - 1].t_s;
  }
  EXPECT_GE(pull_time, 0.2 / 0.14 - 1e-6);
}

// A pull that ends with the arm 4 cm out: the 10 cm retract would take the arm to -6 cm, so it
// is shortened to end with the arm at its lower limit (bisection to well below 1 mm), and every
// step stays within the arm's limits. The same pull ending 15 cm out keeps the full 10 cm.
TEST(TrajectoryTest, RetractStopsAtTheArmsLimit) {
  const Fixture f;
  const int arm = f.robot.joints()[f.robot.JointIndex("joint_arm")].q_index;
  auto pull_to_arm = [&](double arm_end_m) {
    Eigen::VectorXd q = f.q_start;
    q[arm] = arm_end_m;
    const Eigen::Vector3d end = f.ik.GraspOf(q).p_BG;
    const Eigen::Vector3d w_int = end - Eigen::Vector3d(0, 0.2, 0);
    const Eigen::Vector3d mid = end - Eigen::Vector3d(0, 0.1, 0);
    Psi psi;
    psi.v = {w_int.x(), w_int.y(), w_int.z(), mid.x(), mid.y(), mid.z(), end.x(), end.y(), end.z(), 0, 0, 0, 1};
    return MakeTrajectory(f.robot, f.ik, f.q_start, psi);
  };
  const Trajectory short_pull = pull_to_arm(0.04);
  ASSERT_FALSE(short_pull.ik_failure);
  const double retract_m = (short_pull.waypoints[4] - short_pull.waypoints[3]).norm();
  EXPECT_NEAR(retract_m, 0.04, 1e-3);
  double arm_min = 1.0;
  for (const TrajectoryStep& s : short_pull.steps) arm_min = std::min(arm_min, s.q[arm]);
  EXPECT_GE(arm_min, -1e-9);
  const Trajectory long_pull = pull_to_arm(0.15);
  EXPECT_NEAR((long_pull.waypoints[4] - long_pull.waypoints[3]).norm(), 0.10, 1e-12);
}

TEST(TrajectoryTest, DeterministicAndValidated) {
  const Fixture f;
  const Trajectory a = MakeTrajectory(f.robot, f.ik, f.q_start, f.DrawerPull());
  const Trajectory b = MakeTrajectory(f.robot, f.ik, f.q_start, f.DrawerPull());
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (size_t i = 0; i < a.steps.size(); ++i) EXPECT_EQ(a.steps[i].q, b.steps[i].q);
  TrajectoryOptions bad;
  bad.max_step_m = 0;
  EXPECT_THROW(MakeTrajectory(f.robot, f.ik, f.q_start, f.DrawerPull(), bad), std::invalid_argument);
  EXPECT_THROW(MakeTrajectory(f.robot, f.ik, Eigen::VectorXd::Zero(2), f.DrawerPull()),
               std::invalid_argument);
}

TEST(JointMoveTest, GoesFromOnePostureToTheOtherWithinTheStepLimitsAndSpeeds) {
  Fixture f;
  Eigen::VectorXd to = f.q_start;
  to[f.robot.joints()[f.robot.JointIndex("joint_lift")].q_index] += 0.1;
  to[f.robot.joints()[f.robot.JointIndex("joint_wrist_yaw")].q_index] += 0.5;
  const TrajectoryOptions options;
  const Trajectory t = MakeJointMove(f.robot, f.ik, f.q_start, to, options);
  ASSERT_GE(t.steps.size(), 2u);
  EXPECT_EQ(t.steps.front().q, f.q_start);
  EXPECT_TRUE(t.steps.back().q.isApprox(to, 1e-12));
  const Eigen::VectorXd speeds = DefaultSpeeds(f.robot, options);
  for (std::size_t k = 1; k < t.steps.size(); ++k) {
    const Eigen::VectorXd dq = t.steps[k].q - t.steps[k - 1].q;
    const double dt = t.steps[k].t_s - t.steps[k - 1].t_s;
    ASSERT_GT(dt, 0.0);
    EXPECT_LE(dq.cwiseAbs().maxCoeff(), options.max_step_rad + 1e-12);  // 2 degrees
    EXPECT_LE(std::abs(dq[f.robot.joints()[f.robot.JointIndex("joint_lift")].q_index]), options.max_step_m + 1e-12);
    for (int i = 0; i < dq.size(); ++i) EXPECT_LE(std::abs(dq[i]) / dt, speeds[i] * (1 + 1e-9)) << i;
    EXPECT_FALSE(t.steps[k].gripper_closed);
    EXPECT_FALSE(t.steps[k].contact_allowed);
  }
  EXPECT_THROW(MakeJointMove(f.robot, f.ik, f.q_start, Eigen::VectorXd::Zero(3), options), std::invalid_argument);
}

TEST(ReturnMoveTest, LeavesWhatTheGripperTouchesFirstThenGoesBack) {
  Fixture f;
  // Stopped with the arm out and a fingertip on something (a guarded stop at a handle).
  Eigen::VectorXd stopped = f.q_start;
  stopped[f.robot.joints()[f.robot.JointIndex("joint_arm")].q_index] = 0.3;
  const Eigen::Vector3d g = f.ik.GraspOf(stopped).p_BG;
  // At a fingertip: the open fingers' tips are 4.5 cm either side of G along the closing axis (x of G).
  const Eigen::Vector3d x_G = f.robot.ForwardKinematics(stopped)[f.ik.grasp_link()].linear().col(0);
  const Scene scene = Scene::FromPoints({(g + 0.045 * x_G).cast<float>()}, {});
  const Screen screen(f.robot, scene);
  const Trajectory plain = MakeJointMove(f.robot, f.ik, stopped, f.q_start);
  const Trajectory back = MakeReturnMove(f.robot, f.ik, stopped, f.q_start);
  EXPECT_EQ(screen.Check(plain).reason, "scene_collision");  // no contact zone: refused where it stands
  const Verdict v = screen.Check(back);
  EXPECT_TRUE(v.ok) << v.reason << " " << v.link << " " << v.detail;
  // The leaving part: the gripper open, the arm in by 10 cm, contact allowed; then no contact.
  const int arm = f.robot.joints()[f.robot.JointIndex("joint_arm")].q_index;
  ASSERT_GE(back.steps.size(), 3u);
  EXPECT_TRUE(back.w_interaction.isApprox(g, 1e-12));
  std::size_t k = 0;
  while (k < back.steps.size() && back.steps[k].contact_allowed) ++k;
  ASSERT_GT(k, 1u);
  EXPECT_NEAR(back.steps[k - 1].q[arm], 0.2, 1e-9);
  for (std::size_t i = k; i < back.steps.size(); ++i) EXPECT_FALSE(back.steps[i].contact_allowed) << i;
  for (const TrajectoryStep& s : back.steps) EXPECT_FALSE(s.gripper_closed);
  EXPECT_TRUE(back.steps.back().q.isApprox(f.q_start, 1e-12));
}

TEST(PsiTest, FromVectorNamesTheProblem) {
  EXPECT_THROW(Psi::FromVector(std::vector<double>(12, 0.0), "samples.jsonl:3"), std::invalid_argument);
  try {
    Psi::FromVector(std::vector<double>(12, 0.0), "samples.jsonl:3");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("samples.jsonl:3: psi must have 13 numbers, got 12"),
              std::string::npos);
  }
  std::vector<double> v(13, 0.0);
  v[4] = NAN;
  EXPECT_THROW(Psi::FromVector(v, "x"), std::invalid_argument);
}

}  // namespace
}  // namespace whirl::twin
