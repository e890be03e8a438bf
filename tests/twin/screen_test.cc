#include "whirl/twin/screen.h"

#include <filesystem>
#include <random>
#include <tuple>

#include "whirl/twin/collision_geometry.h"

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

// Issue 16, at library level: with the Stretch at lift 0.6, arm 0.1 the left finger's box (open,
// turned 0.19 rad outwards) has its outer face's centre at (0.01164, -0.40081, 0.73515), normal
// (0.9816, 0.1909, 0). Scene A holds an obstacle 1 cm out along the normal; scene B adds another
// 2.5 cm beyond it, in the next voxel. Both must fail at step 0 on the near one: before the fix, B's second
// point overwrote the first in the lookup grid and B passed step 0.
TEST_F(ScreenTest, AnObstacleNextToAnotherStillStopsTheFinger) {
  Eigen::VectorXd q = robot_.ZeroPositions();
  q[Q("joint_lift")] = 0.6;
  q[Q("joint_arm")] = 0.1;
  Psi psi;
  psi.v = {0.3, -0.75, 1.0, 0.3, -0.70, 1.0, 0.3, -0.65, 1.0, 0, 0, 0, 1};
  const std::vector<Eigen::Vector3f> a = {{-0.283f, -1.084f, 1.089f}, {0.02148f, -0.39893f, 0.73515f}};
  const std::vector<Eigen::Vector3f> b = [&a] {
    std::vector<Eigen::Vector3f> out(a);
    out.emplace_back(0.04602f, -0.39416f, 0.73515f);
    return out;
  }();
  const Trajectory t = MakeTrajectory(robot_, ik_, q, psi);
  for (const std::vector<Eigen::Vector3f>* points : {&a, &b}) {
    const Scene scene = Scene::FromPoints(*points, {});
    const Screen screen(robot_, scene);
    const Verdict v = screen.Check(t);
    EXPECT_EQ(v.reason, "scene_collision") << points->size() << " points";
    EXPECT_EQ(v.step, 0);
    EXPECT_EQ(v.link, "link_gripper_finger_left");
    ASSERT_TRUE(v.obstacle_B);
    // The point itself (the box of the one point in its voxel), 1 cm from the finger.
    EXPECT_NEAR(v.obstacle_B->x(), 0.02148, 1e-6);
    EXPECT_NEAR(v.obstacle_B->y(), -0.39893, 1e-6);
    EXPECT_NEAR(v.obstacle_B->z(), 0.73515, 1e-6);
    EXPECT_NEAR(*v.distance_m, 0.01, 1e-4);
  }
}

// The clearance is to the voxel's cube, not to a point inside it: a box probe (10 x 6 x 4 cm)
// placed by hand so that its nearest face, edge or corner is a given gap from one 2 cm voxel's.
class ProbeTest : public ::testing::Test {
 protected:
  RobotModel probe_ = RobotModel::LoadUrdf(std::filesystem::path(WHIRL_SOURCE_DIR) / "tests/twin/data/probe.urdf");

  // The probe with its centre at p (B) and turned by yaw about z, then roll about x.
  Eigen::VectorXd At(const Eigen::Vector3d& p, double yaw = 0, double roll = 0) const {
    Eigen::VectorXd q = probe_.ZeroPositions();
    const char* names[] = {"x", "y", "z", "turn_z", "turn_x"};
    const double values[] = {p.x(), p.y(), p.z(), yaw, roll};
    for (int i = 0; i < 5; ++i) q[probe_.joints()[probe_.JointIndex(names[i])].q_index] = values[i];
    return q;
  }
  // One voxel filled with what the camera saw: points at the 2 cm cube's lower corner and just
  // inside its upper one, [0.2, 0.2199] x [y0, y0 + 0.0199] x [1 + z0, 1 + z0 + 0.0199] (a metre
  // up, clear of the floor band).
  static Scene OneVoxel(double y0, double z0) {
    const Eigen::Vector3d lo(0.2, y0, 1 + z0);
    return Scene::FromPoints({lo.cast<float>(), (lo + Eigen::Vector3d::Constant(0.0199)).cast<float>()}, {});
  }
  static constexpr double kUp = 1.0;
  Verdict Check(const Scene& scene, const Eigen::VectorXd& q) const {
    const Screen screen(probe_, scene);
    return screen.CheckConfiguration(q, nullptr, Eigen::Vector3d::Zero());
  }
};

TEST_F(ProbeTest, FaceEdgeAndCornerGaps) {
  const Eigen::Vector3d half(0.05, 0.03, 0.02);
  // Face to face along x: the cube's -x face at 0.2, the probe's +x face at 0.2 - gap.
  const Scene face = OneVoxel(0.0, 0.0);
  // Edge to edge in the x-y diagonal; corner to corner along (1, 1, 1).
  const Scene edge = OneVoxel(0.2, 0.0), corner = OneVoxel(0.2, 0.2);
  for (const double gap : {0.005, 0.015, 0.019, 0.021, 0.025}) {
    const bool want_hit = gap < 0.02;
    const Eigen::Vector3d p_face(0.2 - gap - half.x(), 0.0, kUp);
    const Eigen::Vector3d p_edge = Eigen::Vector3d(0.2, 0.2, kUp) - Eigen::Vector3d(1, 1, 0) * gap / std::sqrt(2.0) -
                                   Eigen::Vector3d(half.x(), half.y(), 0.0);
    const Eigen::Vector3d p_corner =
        Eigen::Vector3d(0.2, 0.2, 0.2 + kUp) - Eigen::Vector3d::Ones() * gap / std::sqrt(3.0) - half;
    for (const auto& [scene, p, what] : {std::tuple{&face, p_face, "face"}, std::tuple{&edge, p_edge, "edge"},
                                         std::tuple{&corner, p_corner, "corner"}}) {
      const Verdict v = Check(*scene, At(p));
      EXPECT_EQ(!v.ok, want_hit) << what << " gap " << gap << ": " << v.detail;
      if (!v.ok) {
        EXPECT_EQ(v.reason, "scene_collision");
        ASSERT_TRUE(v.distance_m);
        // GJK's distance to the cube; Bullet stops at a relative error of about 1e-3.
        EXPECT_NEAR(*v.distance_m, gap, 2e-5) << what;
      }
      // The voxel's centre is gap + half a face (1 cm), half a face diagonal (1.41 cm) or half the
      // cube's diagonal (1.73 cm) farther: a point-to-centre check would have passed every gap here
      // but the face's 5 mm.
    }
  }
}

// Turned probes against one voxel: the screen's verdict against the distance to the cube
// measured by dense sampling. The minimum over a 41^3 grid of the cube's points is never below
// the true distance and at most half a grid diagonal (0.43 mm) above it.
TEST_F(ProbeTest, TurnedProbeAgainstSampledDistance) {
  const Scene scene = OneVoxel(0.0, 0.0);
  const Eigen::Vector3d centre(0.21, 0.01, kUp + 0.01);
  const Eigen::AlignedBox3d seen = scene.obstacle_boxes().at(0);
  const ShapeGeometry g = PrepareShape(probe_.links()[probe_.LinkIndex("probe")].collisions[0]);
  std::mt19937_64 rng(160);
  std::uniform_real_distribution<double> U(-1, 1);
  const double step = 0.0199 / 40, slack = 0.5 * step * std::sqrt(3.0);
  int hits = 0, clears = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double yaw = U(rng) * M_PI, roll = U(rng) * M_PI;
    // Somewhere 0-6 cm from the cube's surface, in a random direction.
    const Eigen::Vector3d dir = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    const Eigen::Vector3d p = centre + dir * (0.01 + 0.02 + 0.06 * (U(rng) + 1) / 2 + 0.03);
    const Eigen::VectorXd q = At(p, yaw, roll);
    const Pose X_BS = probe_.ForwardKinematics(q)[probe_.LinkIndex("probe")];
    const Pose X_SB = X_BS.inverse();
    double sampled = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 40; ++i)
      for (int j = 0; j <= 40; ++j)
        for (int k = 0; k <= 40; ++k) {
          const Eigen::Vector3d c = seen.min() + Eigen::Vector3d(i, j, k) * step;
          sampled = std::min(sampled, g.SignedDistance(X_SB * c));
        }
    const Verdict v = Check(scene, q);
    if (sampled < 0.02) {
      EXPECT_FALSE(v.ok) << "sampled " << sampled;
      ++hits;
    } else if (sampled - slack >= 0.02) {
      EXPECT_TRUE(v.ok) << "sampled " << sampled << ": " << v.detail;
      ++clears;
    }
    // Apart, the reported distance is the cube's (overlapping, GJK reports a penetration depth).
    if (!v.ok && sampled > 0) {
      EXPECT_NEAR(*v.distance_m, sampled, slack + 2e-5);
    }
  }
  // Both outcomes are exercised.
  EXPECT_GT(hits, 50);
  EXPECT_GT(clears, 50);
}

}  // namespace
}  // namespace whirl::twin
