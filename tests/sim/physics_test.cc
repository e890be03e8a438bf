#include "whirl/sim/physics.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "source_dir.h"

#include "test_tmp.h"

#include "whirl/twin/stretch_ik.h"

namespace whirl::sim {
namespace {

namespace fs = std::filesystem;

using whirl::testing::kSource;
using whirl::testing::kTasks;
constexpr double kDt = 1.0 / 240.0;  // PhysicsOptions' default time step

// kitchen_a.urdf's drawer: the drawer link and its handle, merged into one body.
constexpr double kDrawerMass_kg = 3.705 + 0.140;
constexpr double kDrawerDamping = 8.0;   // N s/m
constexpr double kDrawerFriction = 4.0;  // N

class PhysicsTest : public ::testing::Test {
 protected:
  twin::RobotModel robot_ = twin::RobotModel::LoadUrdf(kSource / "assets/stretch/stretch.urdf");
  twin::StretchIk ik_{robot_};

  Task Load(const std::string& name) const { return LoadTaskYaml(kTasks / (name + ".yaml"), robot_); }
  int Q(const Task& task, const std::string& joint) const {
    return task.kitchen.joints()[task.kitchen.JointIndex(joint)].q_index;
  }
  // Ψ from three points in B, the wrist at yaw 0, pitch 0 and `roll`.
  static twin::Psi MakePsi(const Eigen::Vector3d& w_int, const Eigen::Vector3d& w_mid,
                     const Eigen::Vector3d& w_end, double roll, bool closed = true) {
    twin::Psi psi;
    psi.v = {w_int.x(), w_int.y(), w_int.z(), w_mid.x(), w_mid.y(), w_mid.z(), w_end.x(), w_end.y(),
             w_end.z(), 0.0, 0.0, roll, closed ? 1.0 : 0.0};
    return psi;
  }
  // The handle's grasp point in B and the object joint's direction of travel there (B).
  static Eigen::Vector3d DrawerAxis_B(const Task& task) {
    return (HandlePosition_B(task, task.object_start + 0.1) - HandlePosition_B(task, task.object_start))
        .normalized();
  }
  // The drawer pulled 0.10 then 0.22 m along its axis from the handle, fingers closing across
  // the horizontal bar (roll pi/2: the fingers above and below it).
  twin::Psi TrueHandlePull(const Task& task, double roll = M_PI / 2) const {
    const Eigen::Vector3d h = HandlePosition_B(task, task.object_start);
    const Eigen::Vector3d axis = DrawerAxis_B(task);
    return MakePsi(h, h + 0.10 * axis, h + 0.22 * axis, roll);
  }
  EpisodeOutcome Run(const Task& task, const twin::Psi& psi, const twin::TrajectoryOptions& options = {}) const {
    const twin::Trajectory trajectory = twin::MakeTrajectory(robot_, ik_, StartPositions(task, robot_), psi, options);
    EXPECT_FALSE(trajectory.ik_failure) << *trajectory.ik_failure;
    return RunEpisode(task, robot_, trajectory);
  }
  // The start posture with the lift at 1.05 m: the hand 1.19 m up, above every counter top, so
  // that the kitchen's parts move free of the robot (at the start posture the gripper stands
  // where a drawer opened past about 0.28 m would be).
  Eigen::VectorXd ClearOfTheKitchen(const Task& task) const {
    Eigen::VectorXd q = StartPositions(task, robot_);
    q[robot_.joints()[robot_.JointIndex("joint_lift")].q_index] = 1.05;
    return q;
  }
  const ContactRecord* FindContact(const EpisodeOutcome& o, const std::string& robot_part,
                                   const std::string& kitchen_link) const {
    for (const ContactRecord& c : o.contacts) {
      if (c.robot_link.find(robot_part) != std::string::npos && c.kitchen_link == kitchen_link) return &c;
    }
    return nullptr;
  }
};

// The expected travel of a body of mass m sliding at v0 against viscous damping c and Coulomb
// friction F until it stops: m dv/dt = -c v - F gives x = (m/c) (v0 - (F/c) ln(1 + c v0 / F)),
// and x = m v0^2 / (2 F) for c = 0.
double SlideDistance(double m, double c, double friction, double v0) {
  if (c == 0) return m * v0 * v0 / (2 * friction);
  return (m / c) * (v0 - (friction / c) * std::log(1 + c * v0 / friction));
}

TEST_F(PhysicsTest, EveryShippedKitchenRestsStill) {
  // Gravity, the dishwasher springs and friction hold every joint of every kitchen where it is,
  // with the robot standing at its start posture, clear of the kitchen.
  const std::vector<Task> tasks = LoadTasks(kTasks);
  ASSERT_EQ(tasks.size(), 15u);
  for (const Task& task : tasks) {
    SCOPED_TRACE(task.name);
    KitchenPhysics physics(task, robot_);
    const Eigen::VectorXd q0 = physics.kitchen_positions();
    EXPECT_LT((q0 - KitchenPositions(task, task.object_start)).norm(), 1e-12);
    physics.Step(StartPositions(task, robot_), false, 2.0);
    EXPECT_NEAR(physics.time_s(), 2.0, 1e-9);
    const Eigen::VectorXd q = physics.kitchen_positions();
    for (const twin::Joint& j : task.kitchen.joints()) {
      if (j.q_index < 0) continue;
      // The brief's tolerances: 1 mm of travel, 0.005 rad of turn.
      EXPECT_NEAR(q[j.q_index], q0[j.q_index], j.type == twin::JointType::kPrismatic ? 1e-3 : 5e-3) << j.name;
    }
    const EpisodeOutcome o = physics.outcome();
    EXPECT_TRUE(o.contacts.empty()) << o.contacts.front().robot_link << "/" << o.contacts.front().kitchen_link;
    EXPECT_FALSE(o.stopped);
  }
}

TEST_F(PhysicsTest, DishwasherDoorStaysWhereItIsLeft) {
  // Each kitchen's dishwasher spring carries 0.8 of the door's gravity torque at small angles and
  // the hinge friction the rest (kitchen_a.urdf's comment), so a door left at 0.5 rad stays.
  for (const char* name : {"dishwasher_a", "dishwasher_b", "dishwasher_c", "dishwasher_d", "dishwasher_e"}) {
    SCOPED_TRACE(name);
    const Task task = Load(name);
    KitchenPhysics physics(task, robot_);
    physics.Reset(KitchenPositions(task, 0.5), ClearOfTheKitchen(task));
    physics.Step(ClearOfTheKitchen(task), false, 2.0);
    // The brief's tolerance: 0.02 rad over 2 s.
    EXPECT_NEAR(physics.kitchen_positions()[Q(task, task.object_joint)], 0.5, 0.02);
  }
}

TEST_F(PhysicsTest, DishwasherDoorFallsOpenWithoutItsSpring) {
  const Task task = Load("dishwasher_a");
  KitchenDynamics dynamics = LoadKitchenDynamics(task.kitchen_urdf);
  ASSERT_GT(dynamics.joints.at("dishwasher_hinge").spring_stiffness, 0.0);
  dynamics.joints.at("dishwasher_hinge").spring_stiffness = 0.0;
  KitchenPhysics physics(task, robot_, dynamics);
  const int q = Q(task, "dishwasher_hinge");
  physics.Reset(KitchenPositions(task, 0.5), ClearOfTheKitchen(task));
  // Gravity's torque at 0.5 rad, m g r sin(0.5) = 6.0 * 9.81 * 0.377 * 0.48 = 10.6 N m, beats
  // the friction's 3.3 N m: the door swings down within a second.
  physics.Step(ClearOfTheKitchen(task), false, 0.2);
  EXPECT_GT(physics.kitchen_positions()[q], 0.55);
  physics.Step(ClearOfTheKitchen(task), false, 1.8);
  // ... onto its 1.4 rad limit, which holds it to the limit constraint's few-milliradian give.
  EXPECT_NEAR(physics.kitchen_positions()[q], 1.4, 0.01);
  EXPECT_NEAR(physics.kitchen_velocities()[q], 0.0, 1e-3);
}

TEST_F(PhysicsTest, DampingAndFrictionStopASlidingDrawer) {
  const Task task = Load("drawer_a");
  const int q = Q(task, "drawer_joint");
  const double v0 = 0.5;  // m/s
  // With the URDF's damping and friction, and with friction alone.
  KitchenDynamics frictional = LoadKitchenDynamics(task.kitchen_urdf);
  frictional.joints.at("drawer_joint").damping = 0.0;
  for (const auto& [dynamics, damping] :
       std::vector<std::pair<KitchenDynamics, double>>{{LoadKitchenDynamics(task.kitchen_urdf), kDrawerDamping},
                                                        {frictional, 0.0}}) {
    SCOPED_TRACE(damping);
    KitchenPhysics physics(task, robot_, dynamics);
    Eigen::VectorXd q0 = KitchenPositions(task, 0.05);
    Eigen::VectorXd v = Eigen::VectorXd::Zero(q0.size());
    v[q] = v0;
    physics.Reset(q0, ClearOfTheKitchen(task), v);
    physics.Step(ClearOfTheKitchen(task), false, 2.0);
    const double travelled = physics.kitchen_positions()[q] - 0.05;
    const double expected = SlideDistance(kDrawerMass_kg, damping, kDrawerFriction, v0);
    // Stopped (the friction motor holds it exactly once the speed is gone).
    EXPECT_NEAR(physics.kitchen_velocities()[q], 0.0, 1e-9);
    // The semi-implicit Euler step moves the drawer by v(t + dt) dt, so for a falling speed its
    // travel lies within one step's travel at the initial speed (v0 dt = 2.1 mm) of the
    // integral; the explicit damping adds c dt / m = 0.9 % of the distance (0.7 mm).
    EXPECT_NEAR(travelled, expected, v0 * kDt + 0.01 * expected) << "expected " << expected;
  }
}

TEST_F(PhysicsTest, LimitStopsADrawerThrownPastItsTravel) {
  const Task task = Load("drawer_a");
  const int q = Q(task, "drawer_joint");
  KitchenPhysics physics(task, robot_);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(task.kitchen.num_positions());
  v[q] = 1.0;  // free, it would slide SlideDistance(3.845, 8, 4, 1) = 0.217 m from 0.3 m
  physics.Reset(KitchenPositions(task, 0.3), ClearOfTheKitchen(task), v);
  double highest = 0.0;
  for (int i = 0; i < 240; ++i) {
    physics.Step(ClearOfTheKitchen(task), false, kDt);
    highest = std::max(highest, physics.kitchen_positions()[q]);
  }
  // The brief's tolerance: the upper limit, 0.40 m, within 5 mm, at rest.
  EXPECT_NEAR(physics.kitchen_positions()[q], 0.40, 0.005);
  EXPECT_LT(highest, 0.405);
  EXPECT_NEAR(physics.kitchen_velocities()[q], 0.0, 1e-6);
}

TEST_F(PhysicsTest, LimitStopsADrawerPulledPastItsTravel) {
  // The robot stands 10 cm further back, so that its arm can pull the handle 0.45 m: 5 cm past
  // the drawer's 0.40 m travel (no retract after, which would take the arm past its own limit).
  // It starts with the arm all in, so that the return to the start after the pull retracts the
  // hand further instead of pushing the drawer back off its limit.
  Task task = Load("drawer_a");
  task.X_WB.translation().y() += 0.10;
  task.start_posture["joint_arm"] = 0.0;
  const Eigen::Vector3d h = HandlePosition_B(task, 0.0);
  const Eigen::Vector3d axis = DrawerAxis_B(task);
  twin::TrajectoryOptions no_retract;
  no_retract.retract_m = 0.0;
  const EpisodeOutcome o = Run(task, MakePsi(h, h + 0.2 * axis, h + 0.45 * axis, M_PI / 2), no_retract);
  EXPECT_TRUE(o.grasped);
  // Against the limit the constraint pulls with all it has, and the pads slip: broken by force.
  EXPECT_EQ(o.grasp_end, GraspEnd::kBrokeForce);
  // The brief's tolerance: the upper limit within 5 mm.
  EXPECT_NEAR(o.joint_end.at("drawer_joint"), 0.40, 0.005);
  EXPECT_FALSE(o.stopped) << o.stop_reason;
}

TEST_F(PhysicsTest, PullsTheDrawerOpenByItsHandle) {
  const Task task = Load("drawer_a");
  const EpisodeOutcome o = Run(task, TrueHandlePull(task));
  EXPECT_TRUE(o.grasped);
  EXPECT_TRUE(o.grasp_miss.empty()) << o.grasp_miss;
  EXPECT_EQ(o.grasp_end, GraspEnd::kReleased);
  EXPECT_GT(o.grasp_end_t_s, o.grasp_t_s);
  EXPECT_TRUE(o.success);
  EXPECT_FALSE(o.stopped) << o.stop_reason;
  // The hand moves the handle 0.22 m. The pinned point lags the hand by v dt / ERP (a few mm at
  // the arm's 0.14 m/s), and after the release the drawer coasts against damping and friction
  // (SlideDistance(3.845, 8, 4, 0.14) = 8 mm): 2 cm covers both with room.
  EXPECT_NEAR(o.object_displacement, 0.22, 0.02);
  EXPECT_NEAR(o.joint_end.at("drawer_joint") - o.joint_start.at("drawer_joint"), o.object_displacement, 1e-12);
  // The other joints of the kitchen did not move.
  EXPECT_NEAR(o.joint_end.at("door_hinge"), 0.0, 5e-3);
  EXPECT_NEAR(o.joint_end.at("dishwasher_hinge"), 0.0, 5e-3);
}

TEST_F(PhysicsTest, FingersClosingAlongTheBarDoNotGrasp) {
  Task task = Load("drawer_a");
  // At roll 0 the open fingers lie side by side along the bar, so on the approach they meet it:
  // the drawer is closed, against its limit, and the guarded contact stops the arm.
  const EpisodeOutcome closed = Run(task, TrueHandlePull(task, /*roll=*/0.0));
  EXPECT_FALSE(closed.grasped);
  EXPECT_TRUE(closed.stopped);
  EXPECT_NE(closed.stop_reason.find("finger"), std::string::npos) << closed.stop_reason;
  EXPECT_NE(closed.stop_reason.find("drawer_handle"), std::string::npos) << closed.stop_reason;
  // Against the limit the solver would push back with thousands of newtons; the robot's push is
  // capped (max_push_force_n) and the filtered force passes stop_force_n within a few steps.
  EXPECT_GT(closed.push_capped_steps, 0);
  EXPECT_NEAR(closed.joint_end.at("drawer_joint"), 0.0, 1e-3);
  // With the drawer 10 cm open the fingers push it in until the hand stops, then close on it at
  // 0 degrees to the bar.
  task.object_start = 0.10;
  const EpisodeOutcome open = Run(task, TrueHandlePull(task, /*roll=*/0.0));
  EXPECT_FALSE(open.grasped);
  EXPECT_FALSE(open.stopped) << open.stop_reason;
  EXPECT_NE(open.grasp_miss.find("0.0 deg"), std::string::npos) << open.grasp_miss;
  EXPECT_NE(open.grasp_miss.find("at least 60.0 deg"), std::string::npos) << open.grasp_miss;
  EXPECT_LT(open.object_displacement, 0.0);  // pushed in, never pulled
  EXPECT_FALSE(open.success);
}

TEST_F(PhysicsTest, AGraspCentreShortOfTheHandleDoesNotGrasp) {
  const Task task = Load("drawer_a");
  twin::Psi psi = TrueHandlePull(task);
  psi.v[1] += 0.05;  // w_interaction 5 cm in front of the handle (towards the robot, +y of B)
  const EpisodeOutcome o = Run(task, psi);
  EXPECT_FALSE(o.grasped);
  EXPECT_NE(o.grasp_miss.find("5.0 cm"), std::string::npos) << o.grasp_miss;
  EXPECT_NE(o.grasp_miss.find("across the closing axis"), std::string::npos) << o.grasp_miss;
  // The open hand passes the bar by: nothing moves it.
  EXPECT_NEAR(o.object_displacement, 0.0, 1e-3);
  EXPECT_FALSE(o.success);
}

TEST_F(PhysicsTest, OpensTheDoorAlongItsArc) {
  const Task task = Load("door_a");
  auto on_arc = [&](double angle) {
    return Eigen::Vector3d(task.X_WB.inverse() * HandlePose_W(task, angle).translation());
  };
  // The vertical bar with the fingers horizontal (roll 0): they close across it. The hand moves
  // in straight lines between points of the handle's arc; the chords stray up to 1 cm from it
  // (r (1 - cos 0.225) with r = 0.40 m), which the grasp takes as drift.
  const twin::Trajectory trajectory = twin::MakeTrajectory(robot_, ik_, StartPositions(task, robot_),
                                               MakePsi(on_arc(0.0), on_arc(0.45), on_arc(0.9), 0.0));
  double at_release = -1.0;
  bool was_grasped = false;
  const EpisodeOutcome o = RunEpisode(task, robot_, trajectory, {}, [&](const EpisodeFrame& f) {
    if (was_grasped && !f.grasped) at_release = f.q_kitchen[Q(task, "door_hinge")];
    was_grasped = f.grasped;
  }, /*frame_period_s=*/kDt);
  EXPECT_TRUE(o.grasped);
  EXPECT_EQ(o.grasp_end, GraspEnd::kReleased);
  // The door followed the hand to its last point, 0.9 rad: the pinned point lags the hand by a
  // few mm (0.02 rad is 8 mm at the handle's 0.40 m radius).
  EXPECT_NEAR(at_release, 0.9, 0.02);
  EXPECT_TRUE(o.success);
  EXPECT_FALSE(o.stopped) << o.stop_reason;
  // The hand's sweep back to the start posture brushes the door and pushes it back some (to
  // 0.75 rad when this was written): still past the success angle, 0.5 rad.
  EXPECT_GT(o.object_displacement, 0.6);
  EXPECT_LT(o.object_displacement, 0.95);
}

TEST_F(PhysicsTest, PullingSidewaysBreaksTheGrasp) {
  const Task task = Load("drawer_a");
  twin::Psi psi = TrueHandlePull(task);
  psi.v[6] += 0.10;  // w_end 10 cm along x of B, across the drawer's axis
  const EpisodeOutcome o = Run(task, psi);
  EXPECT_TRUE(o.grasped);
  // The drawer cannot move sideways at all, so its rails, not the pads, take the sideways pull
  // and the grasp ends by drift.
  EXPECT_EQ(o.grasp_end, GraspEnd::kBrokeDrift);
  EXPECT_LT(o.grasp_end_t_s, o.duration_s);
  // The hand pulled 0.22 m along the axis; the drawer followed it for the first 0.10 m and then
  // only until the pads had slipped 3 cm sideways (30 % of the last segment's 12 cm along it).
  EXPECT_GT(o.object_displacement, 0.10);
  EXPECT_LT(o.object_displacement, 0.22 - 0.05);
}

TEST_F(PhysicsTest, PushesADrawerClosedByContact) {
  Task task = Load("drawer_a");
  task.object_start = 0.20;
  task.goal = TaskGoal::kClose;
  const Eigen::Vector3d h = HandlePosition_B(task, 0.20);
  const Eigen::Vector3d axis = DrawerAxis_B(task);
  // The open fingers straddle the bar (roll pi/2) and their tips push on the drawer's front.
  const EpisodeOutcome o = Run(task, MakePsi(h, h - 0.10 * axis, h - 0.21 * axis, M_PI / 2, false));
  EXPECT_FALSE(o.grasped);
  EXPECT_FALSE(o.stopped) << o.stop_reason;
  // The tips start 29 mm from the front (35 mm stand-off, 6 mm of fingertip beyond G), so the
  // hand pushes the front 0.181 m, and the drawer coasts up to 8 mm after the hand stops:
  // 0.185 m, within 1 cm.
  EXPECT_NEAR(o.object_displacement, 0.185, 0.01);
  EXPECT_TRUE(o.success);
  const ContactRecord* c = FindContact(o, "finger", "drawer");
  ASSERT_NE(c, nullptr);
  EXPECT_GT(c->max_force_n, kDrawerFriction);  // it pushed at least against the friction
  EXPECT_GT(c->last_t_s, c->first_t_s);
}

// A sample of the af2dcfe study (door_b, WHIRL, seed 0) once brought the left finger down onto
// the door's handle from above, a direction the hinge holds, on the return to the start posture.
// The kinematic robot's contact there got an unbounded impulse from the solver, a sliver of which
// turned the door from 0.64 to 1.89 rad (its limit) within 0.2 s, and the contact record said
// 3.6e7 N. With the gripper of the official description (2026-12-22) that sample no longer
// presses there, so the open gripper pressing the closed door 6 cm into its frame stands in: a
// part pressed where it cannot move. With the push capped at what the Stretch's guarded moves
// allow, no contact exceeds the cap and the door does not jump; without the cap the contact
// takes more than the cap, which is all the cap is for.
TEST_F(PhysicsTest, APartPressedWhereItCannotMoveIsNotFlung) {
  const Task task = Load("door_b");
  const Eigen::Vector3d h = HandlePosition_B(task, 0.0);
  const Eigen::Vector3d in(0, -1, 0);  // into the cabinet, away from the robot
  const twin::Trajectory trajectory = twin::MakeTrajectory(
      robot_, ik_, StartPositions(task, robot_), MakePsi(h, h + 0.03 * in, h + 0.06 * in, 0.0, false));
  ASSERT_FALSE(trajectory.ik_failure);
  const int q = Q(task, "door_hinge");
  auto fastest_turn = [&](const PhysicsOptions& options, EpisodeOutcome* o) {
    double fastest = 0.0, t_prev = 0.0, q_prev = 0.0;
    *o = RunEpisode(task, robot_, trajectory, options, [&](const EpisodeFrame& f) {
      if (f.t_s > t_prev) fastest = std::max(fastest, std::abs(f.q_kitchen[q] - q_prev) / (f.t_s - t_prev));
      t_prev = f.t_s;
      q_prev = f.q_kitchen[q];
    }, /*frame_period_s=*/0.01);
    return fastest;
  };
  auto strongest = [](const EpisodeOutcome& o) {
    double f = 0.0;
    for (const ContactRecord& c : o.contacts) f = std::max(f, c.max_force_n);
    return f;
  };
  EpisodeOutcome capped;
  EXPECT_LT(fastest_turn(PhysicsOptions{}, &capped), 5.0);
  EXPECT_FALSE(capped.grasped);
  EXPECT_GT(capped.push_capped_steps, 0);
  EXPECT_LE(strongest(capped), PhysicsOptions{}.max_push_force_n + 1e-9);
  PhysicsOptions uncapped;
  uncapped.max_push_force_n = 1e15;
  EpisodeOutcome pressed;
  fastest_turn(uncapped, &pressed);
  EXPECT_EQ(pressed.push_capped_steps, 0);
  EXPECT_GT(strongest(pressed), PhysicsOptions{}.max_push_force_n);
}

TEST_F(PhysicsTest, GuardedStopAtTheCounterTop) {
  const Task task = Load("drawer_a");
  // Into the counter top: 10 cm above the handle (z 0.877 m; the top spans 0.86-0.90 m) and 5 cm
  // further in.
  const Eigen::Vector3d target = HandlePosition_B(task, 0.0) + Eigen::Vector3d(0, -0.05, 0.10);
  const twin::Trajectory trajectory = twin::MakeTrajectory(robot_, ik_, StartPositions(task, robot_),
                                               MakePsi(target, target, target, 0.0, false));
  std::vector<EpisodeFrame> frames;
  const EpisodeOutcome o =
      RunEpisode(task, robot_, trajectory, {}, [&](const EpisodeFrame& f) { frames.push_back(f); });
  EXPECT_TRUE(o.stopped);
  EXPECT_NE(o.stop_reason.find("link_gripper_finger"), std::string::npos) << o.stop_reason;
  EXPECT_NE(o.stop_reason.find("penetrated counter"), std::string::npos) << o.stop_reason;
  EXPECT_GT(o.stop_t_s, 0.0);
  EXPECT_LT(o.stop_t_s, trajectory.duration_s());
  // The episode ends the settle time after the stop.
  EXPECT_NEAR(o.duration_s, o.stop_t_s + 0.5, kDt);
  const ContactRecord* c = FindContact(o, "link_gripper_finger", "counter");
  ASSERT_NE(c, nullptr);
  // The stop comes on the step the penetration passes 1 cm; the arm moves 0.6 mm a step.
  EXPECT_GT(c->max_penetration_m, 0.01);
  EXPECT_LT(c->max_penetration_m, 0.012);
  // After the stop the robot stands still.
  for (const EpisodeFrame& f : frames) {
    if (f.t_s > o.stop_t_s) {
      EXPECT_LT((f.q_robot - frames.back().q_robot).norm(), 1e-12) << f.t_s;
    }
  }
}

TEST_F(PhysicsTest, RunEpisodeReportsFrames) {
  const Task task = Load("drawer_a");
  const twin::Trajectory trajectory = twin::MakeTrajectory(robot_, ik_, StartPositions(task, robot_), TrueHandlePull(task));
  std::vector<EpisodeFrame> frames;
  const EpisodeOutcome o = RunEpisode(task, robot_, trajectory, {}, [&](const EpisodeFrame& f) { frames.push_back(f); },
                                      /*frame_period_s=*/0.1, /*settle_s=*/0.5);
  ASSERT_GT(frames.size(), 10u);
  EXPECT_EQ(frames.front().t_s, 0.0);
  EXPECT_NEAR(frames.back().t_s, o.duration_s, 1e-12);
  EXPECT_NEAR(o.duration_s, trajectory.duration_s() + 0.5, kDt);
  bool saw_grasp = false;
  for (size_t i = 1; i + 1 < frames.size(); ++i) {
    // Every 0.1 s, to the nearest time step.
    EXPECT_NEAR(frames[i].t_s - frames[i - 1].t_s, 0.1, kDt) << i;
    saw_grasp |= frames[i].grasped;
    if (frames[i].grasped) {
      EXPECT_TRUE(frames[i].gripper_closed);
    }
  }
  EXPECT_TRUE(saw_grasp);
  EXPECT_NEAR(frames.back().q_kitchen[Q(task, "drawer_joint")], o.joint_end.at("drawer_joint"), 1e-12);
  // The same episode again: the same outcome, to the bit.
  const EpisodeOutcome plain = RunEpisode(task, robot_, trajectory);
  EXPECT_EQ(OutcomeJson(RunEpisode(task, robot_, trajectory), task), OutcomeJson(plain, task));
  // Observing cuts the trajectory's steps at the frame times (the same straight joint-space
  // lines, rounded differently): the outcome agrees to 0.1 mm (0.06 mm measured: the grasp's
  // constraint carries the rounding through the 0.22 m pull).
  EXPECT_NEAR(plain.object_displacement, o.object_displacement, 1e-4);
  EXPECT_EQ(plain.grasp_t_s, o.grasp_t_s);
  // An empty trajectory is refused.
  EXPECT_THROW(RunEpisode(task, robot_, twin::Trajectory{}), std::invalid_argument);
}

TEST_F(PhysicsTest, OutcomeJsonWritesEveryField) {
  const Task task = Load("drawer_a");
  const std::string json = OutcomeJson(Run(task, TrueHandlePull(task)), task);
  for (const char* field :
       {"\"task\": \"drawer_a\"", "\"joint_start\"", "\"joint_end\"", "\"drawer_joint\"", "\"object_displacement\"",
        "\"success\": true", "\"grasped\": true", "\"grasp_t_s\"", "\"grasp_end\": \"released\"", "\"grasp_end_t_s\"",
        "\"grasp_miss\": \"\"", "\"contacts\"", "\"stopped\": false", "\"stop_reason\"", "\"stop_t_s\"",
        "\"push_capped_steps\"",
        "\"duration_s\""}) {
    EXPECT_NE(json.find(field), std::string::npos) << field << "\n" << json;
  }
}

TEST_F(PhysicsTest, LoadKitchenDynamicsReadsKitchenA) {
  const KitchenDynamics d = LoadKitchenDynamics(kSource / "assets/kitchen/kitchen_a.urdf");
  ASSERT_EQ(d.joints.size(), 3u);  // the three movable joints; fixed ones have no entry
  EXPECT_EQ(d.joints.at("drawer_joint").damping, 8.0);
  EXPECT_EQ(d.joints.at("drawer_joint").friction, 4.0);
  EXPECT_EQ(d.joints.at("drawer_joint").spring_stiffness, 0.0);
  EXPECT_EQ(d.joints.at("door_hinge").damping, 0.3);
  EXPECT_EQ(d.joints.at("door_hinge").friction, 0.2);
  EXPECT_EQ(d.joints.at("dishwasher_hinge").damping, 2.0);
  EXPECT_EQ(d.joints.at("dishwasher_hinge").friction, 3.3);
  EXPECT_EQ(d.joints.at("dishwasher_hinge").spring_stiffness, 17.8);
  EXPECT_EQ(d.joints.at("dishwasher_hinge").spring_reference, 0.0);
  // Six links with an <inertial>: the three moving parts and their handles (the carcass has none).
  ASSERT_EQ(d.links.size(), 6u);
  const LinkInertial& drawer = d.links.at("drawer");
  EXPECT_EQ(drawer.mass_kg, 3.705);
  EXPECT_TRUE(drawer.X_LCom.translation().isApprox(Eigen::Vector3d(0, -0.176, -0.0246)));
  EXPECT_TRUE(drawer.X_LCom.linear().isIdentity());
  EXPECT_TRUE(drawer.inertia.isApprox(Eigen::Vector3d(0.114, 0.0959, 0.197).asDiagonal().toDenseMatrix()));
  EXPECT_EQ(d.links.at("dishwasher_handle").mass_kg, 0.140);
  EXPECT_EQ(d.links.at("dishwasher_handle").inertia(1, 1), 0.00345);
}

TEST_F(PhysicsTest, LoadKitchenDynamicsRejectsMalformedFiles) {
  std::ifstream in(kSource / "assets/kitchen/kitchen_a.urdf");
  std::stringstream text;
  text << in.rdbuf();
  const std::string urdf = text.str();
  const fs::path file = whirl::testing::UniqueTempPath("physics_kitchen") += ".urdf";
  struct Case {
    std::string from, to, message;
  };
  const std::vector<Case> cases = {
      {"damping=\"8.0\"", "damping=\"-8.0\"", "joint 'drawer_joint' <dynamics> damping=\"-8\" must be >= 0"},
      {"friction=\"0.2\"", "friction=\"lots\"", "joint 'door_hinge' <dynamics> friction is 'lots', not a number"},
      {"<mass value=\"3.705\"/>", "<mass value=\"-3.705\"/>", "link 'drawer' <inertial> <mass value=\"-3.705\">"},
      {"ixx=\"0.114\"", "ixx=\"-0.114\"", "link 'drawer' <inertial> <inertia> is not positive definite"},
      {"<gazebo reference=\"dishwasher_hinge\">", "<gazebo reference=\"dishwasher_hinges\">",
       "'dishwasher_hinges' is not a joint of the URDF"},
      {"<springStiffness>17.8</springStiffness>", "<springStiffness>-1</springStiffness>",
       "<springStiffness> -1 must be >= 0"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    std::string broken = urdf;
    const size_t at = broken.find(c.from);
    ASSERT_NE(at, std::string::npos);
    broken.replace(at, c.from.size(), c.to);
    std::ofstream(file) << broken;
    try {
      LoadKitchenDynamics(file);
      ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(file.string() + ":", 0), 0u) << what;  // file:line: first
      EXPECT_NE(what.find(c.message), std::string::npos) << what;
    }
  }
  fs::remove(file);
  EXPECT_THROW(LoadKitchenDynamics(file), std::invalid_argument);  // missing
}

TEST_F(PhysicsTest, OptionsAreChecked) {
  std::string why;
  EXPECT_TRUE(PhysicsOptions{}.IsValid(&why)) << why;
  PhysicsOptions bad;
  bad.time_step_s = 0.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("time_step_s"), std::string::npos);
  bad = {};
  bad.grasp.break_force_n = -1.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("grasp.break_force_n"), std::string::npos);
  bad = {};
  bad.stop_force_filter_s = 0.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("stop_force_filter_s"), std::string::npos);
  bad = {};
  bad.max_push_force_n = 0.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("max_push_force_n"), std::string::npos);
  const Task task = Load("drawer_a");
  bad = {};
  bad.grasp.drift_limit_m = 0.0;
  EXPECT_THROW(KitchenPhysics(task, robot_, bad), std::invalid_argument);
  // A movable link without mass.
  KitchenDynamics massless = LoadKitchenDynamics(task.kitchen_urdf);
  massless.links.erase("drawer");
  massless.links.erase("drawer_handle");
  EXPECT_THROW(KitchenPhysics(task, robot_, massless), std::invalid_argument);
}

}  // namespace
}  // namespace whirl::sim
