#include "whirl/twin/screen.h"

#include <filesystem>

#include <gtest/gtest.h>

namespace whirl::twin {
namespace {

class ScreenTest : public ::testing::Test {
 protected:
  RobotModel robot_ =
      RobotModel::LoadUrdf(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/stretch/stretch.urdf");
  StretchIk ik_{robot_};
  Eigen::VectorXd q_start_ = Start();

  int Q(const char* joint) const { return robot_.joints()[robot_.JointIndex(joint)].q_index; }
  Eigen::VectorXd Start() const {
    Eigen::VectorXd q = robot_.ZeroPositions();
    q[Q("joint_lift")] = 0.6;
    q[Q("joint_arm")] = 0.05;
    return q;
  }
  Eigen::Vector3d StartGrasp() const { return ik_.GraspOf(q_start_).p_BG; }

  static Psi Line(const Eigen::Vector3d& w_int, const Eigen::Vector3d& pull, double yaw = 0.0,
                  bool closed = true) {
    const Eigen::Vector3d mid = w_int + 0.5 * pull, end = w_int + pull;
    Psi psi;
    psi.v = {w_int.x(), w_int.y(), w_int.z(), mid.x(), mid.y(), mid.z(), end.x(), end.y(), end.z(),
             yaw, 0.0, 0.0, closed ? 1.0 : 0.0};
    return psi;
  }
  static void AddPlaneY(std::vector<Eigen::Vector3f>& pts, double y, double x0, double x1,
                        double z0, double z1) {
    for (double x = x0; x <= x1; x += 0.01)
      for (double z = z0; z <= z1; z += 0.01) pts.emplace_back(x, y, z);
  }
  static void AddBox(std::vector<Eigen::Vector3f>& pts, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    for (double x = lo.x(); x <= hi.x(); x += 0.01)
      for (double y = lo.y(); y <= hi.y(); y += 0.01)
        for (double z = lo.z(); z <= hi.z(); z += 0.01) {
          const bool surface = x - lo.x() < 0.01 || hi.x() - x < 0.01 || y - lo.y() < 0.01 ||
                               hi.y() - y < 0.01 || z - lo.z() < 0.01 || hi.z() - z < 0.01;
          if (surface) pts.emplace_back(x, y, z);
        }
  }
  Verdict Run(const std::vector<Eigen::Vector3f>& points, const Psi& psi, ScreenOptions options = {}) {
    const Scene scene = Scene::FromPoints(points, {});
    const Screen screen(robot_, scene, options);
    return screen.Check(MakeTrajectory(robot_, ik_, q_start_, psi));
  }
  bool IsArmChain(const std::string& link) const {
    // Links moved by joint_arm (the telescoping tubes, the wrist and the gripper).
    int l = robot_.LinkIndex(link);
    while (robot_.links()[l].parent_joint >= 0) {
      const Joint& j = robot_.joints()[robot_.links()[l].parent_joint];
      if (j.name == "joint_arm") return true;
      l = j.parent_link;
    }
    return false;
  }
};

TEST_F(ScreenTest, AcceptsAFreeSample) {
  const Eigen::Vector3d g = StartGrasp();
  const Verdict v = Run({}, Line(g + Eigen::Vector3d(0, -0.2, 0.1), {0, 0.15, 0}));
  EXPECT_TRUE(v.ok) << v.reason << ": " << v.detail;
  // A far wall does not matter either.
  std::vector<Eigen::Vector3f> wall;
  AddPlaneY(wall, g.y() - 0.6, -0.8, 0.8, 0.05, 1.4);
  const Verdict w = Run(wall, Line(g + Eigen::Vector3d(0, -0.2, 0.1), {0, 0.15, 0}));
  EXPECT_TRUE(w.ok) << w.reason << ": " << w.detail;
}

TEST_F(ScreenTest, RejectsTheArmThroughAWall) {
  const Eigen::Vector3d g = StartGrasp();
  std::vector<Eigen::Vector3f> wall;
  AddPlaneY(wall, g.y() - 0.15, -0.8, 0.8, 0.05, 1.4);  // between the gripper and the target
  const Verdict v = Run(wall, Line(g + Eigen::Vector3d(0, -0.4, 0.0), {0, 0.1, 0}));
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.reason, "scene_collision");
  EXPECT_TRUE(IsArmChain(v.link)) << v.link;
  ASSERT_TRUE(v.obstacle_B);
  EXPECT_NEAR(v.obstacle_B->y(), g.y() - 0.15, 0.02);  // the wall, to a voxel
  EXPECT_GE(v.step, 1);
}

TEST_F(ScreenTest, RejectsTheBaseIntoACounter) {
  // A counter in front of the robot; reaching 45 cm forward drives the base into it. The arm
  // stays above the counter top.
  const Eigen::Vector3d g = StartGrasp();
  std::vector<Eigen::Vector3f> counter;
  AddBox(counter, {0.25, -0.6, 0.0}, {0.9, 0.6, 0.5});
  const Verdict v = Run(counter, Line(Eigen::Vector3d(g.x() + 0.45, g.y() - 0.25, 0.8), {0, 0.05, 0}));
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.reason, "scene_collision");
  EXPECT_EQ(v.link, "base_link");
}

TEST_F(ScreenTest, RejectsTheWristIntoTheMast) {
  // Turned back by 3 rad with the arm almost retracted, the fingers are in the mast.
  Eigen::VectorXd q = q_start_;
  q[Q("joint_arm")] = 0.02;
  q[Q("joint_wrist_yaw")] = 3.0;
  const Scene empty = Scene::FromPoints({}, {});
  const Screen screen(robot_, empty);
  const Verdict at = screen.CheckConfiguration(q, nullptr, Eigen::Vector3d::Zero());
  EXPECT_EQ(at.reason, "self_collision");
  EXPECT_NE(at.link.find("link_mast"), std::string::npos) << at.link;
  EXPECT_NE(at.link.find("finger"), std::string::npos) << at.link;
  // A sample asking for that wrist angle is rejected on the way there, where the turning gripper
  // first meets the arm.
  const Verdict v = Run({}, Line(ik_.GraspOf(q).p_BG, {0, -0.02, 0}, /*yaw=*/3.0));
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.reason, "self_collision");
  EXPECT_NE(v.link.find("link_gripper"), std::string::npos) << v.link;
  EXPECT_GE(v.step, 1);
}

TEST_F(ScreenTest, HonoursTheContactZone) {
  // A drawer front just behind the handle: the fingers touch it at w_interaction. Inside the
  // contact zone that is allowed; with no zone it is a collision of a gripper link.
  const Eigen::Vector3d g = StartGrasp();
  const Eigen::Vector3d handle = g + Eigen::Vector3d(0, -0.25, 0.1);
  std::vector<Eigen::Vector3f> front;
  AddPlaneY(front, handle.y() - 0.015, handle.x() - 0.15, handle.x() + 0.15, handle.z() - 0.15,
            handle.z() + 0.15);
  const Psi pull = Line(handle, {0, 0.2, 0});
  const Verdict with_zone = Run(front, pull);
  EXPECT_TRUE(with_zone.ok) << with_zone.reason << ": " << with_zone.detail;
  ScreenOptions no_zone;
  no_zone.contact_radius_m = 0.0;
  const Verdict without = Run(front, pull, no_zone);
  EXPECT_FALSE(without.ok);
  EXPECT_EQ(without.reason, "scene_collision");
  EXPECT_TRUE(IsArmChain(without.link)) << without.link;
}

TEST_F(ScreenTest, OrderOfReasons) {
  const Eigen::Vector3d g = StartGrasp();
  ScreenOptions small_box;
  small_box.workspace_B = Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, -0.5, 0.3), Eigen::Vector3d(0.2, 0.2, 1.2));
  // Outside the workspace box: reported before anything else.
  const Verdict ws = Run({}, Line(g + Eigen::Vector3d(0, -0.9, 0), {0, 0.1, 0}), small_box);
  EXPECT_EQ(ws.reason, "workspace");
  // Beyond the arm's reach: a joint limit, naming the joint.
  const Verdict jl = Run({}, Line(g + Eigen::Vector3d(0, -0.9, 0), {0, 0.1, 0}));
  EXPECT_EQ(jl.reason, "joint_limit");
  EXPECT_EQ(jl.link, "joint_arm");
  // Too fast: a lift speed above its 0.15 m/s maximum.
  TrajectoryOptions fast;
  fast.speeds["joint_lift"] = 0.3;
  const Scene empty = Scene::FromPoints({}, {});
  const Screen screen(robot_, empty);
  const Verdict vel = screen.Check(
      MakeTrajectory(robot_, ik_, q_start_, Line(g + Eigen::Vector3d(0, -0.25, 0.3), {0, 0.05, 0}), fast));
  EXPECT_EQ(vel.reason, "velocity");
  EXPECT_EQ(vel.link, "joint_lift");
}

TEST_F(ScreenTest, IsDeterministic) {
  const Eigen::Vector3d g = StartGrasp();
  std::vector<Eigen::Vector3f> wall;
  AddPlaneY(wall, g.y() - 0.15, -0.8, 0.8, 0.05, 1.4);
  const Psi psi = Line(g + Eigen::Vector3d(0, -0.4, 0.0), {0, 0.1, 0});
  const Verdict a = Run(wall, psi), b = Run(wall, psi);
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.link, b.link);
}

}  // namespace
}  // namespace whirl::twin
