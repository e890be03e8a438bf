#include "whirl/sim/task.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "source_dir.h"

#include "test_tmp.h"

#include "whirl/twin/collision_geometry.h"
#include "whirl/twin/stretch_ik.h"

namespace whirl::sim {
namespace {

namespace fs = std::filesystem;

using whirl::testing::kSource;
using whirl::testing::kTasks;

twin::RobotModel Stretch() { return twin::RobotModel::LoadUrdf(kSource / "assets/stretch/stretch.urdf"); }

// The trajectory (docs/notation.md, "The trajectory"): the pre-contact pose is 10 cm back from
// w_interaction along the approach, and the retract 10 cm after w_end; at yaw 0 the gripper
// points along -y of B, so "back" is +y of B.
constexpr double kApproach_m = 0.10;

std::vector<std::string> Names(const std::vector<Task>& tasks) {
  std::vector<std::string> names;
  for (const Task& t : tasks) names.push_back(t.name);
  return names;
}

TEST(TaskTest, EveryShippedTaskLoads) {
  const std::vector<Task> tasks = LoadTasks(kTasks);
  ASSERT_EQ(tasks.size(), 15u);
  std::set<std::string> kitchens;
  for (const Task& t : tasks) {
    SCOPED_TRACE(t.name);
    EXPECT_EQ(t.name.substr(0, t.name.find('_')), ToString(t.type));
    EXPECT_EQ(t.handle_link, std::string(ToString(t.type)) + "_handle");
    EXPECT_EQ(t.goal, TaskGoal::kOpen);
    EXPECT_EQ(t.object_start, 0.0);  // closed: every shipped joint's lower limit
    EXPECT_FALSE(t.description.empty());
    EXPECT_EQ(t.kitchen_urdf.parent_path().filename(), "kitchen");
    EXPECT_EQ(t.robot_urdf.filename(), "stretch.urdf");
    EXPECT_TRUE(t.camera.IsValid(nullptr));
    EXPECT_EQ(t.camera.width_px, 640);
    EXPECT_EQ(t.camera.height_px, 480);
    // The train split reads cameras/d415.yaml, the test split writes a second D415 inline.
    EXPECT_EQ(t.camera_file.empty(), t.split == TaskSplit::kTest);
    EXPECT_TRUE(t.demo.hand == "R" || t.demo.hand == "L");
    kitchens.insert(t.kitchen.name());
  }
  EXPECT_EQ(kitchens.size(), 5u);
  // The two overloads agree.
  const twin::RobotModel stretch = Stretch();
  const Task a = LoadTaskYaml(kTasks / "drawer_a.yaml");
  const Task b = LoadTaskYaml(kTasks / "drawer_a.yaml", stretch);
  EXPECT_TRUE(a.X_WB.isApprox(b.X_WB));
  EXPECT_EQ(a.start_posture, b.start_posture);
  EXPECT_EQ(a.camera.fx_px, 615.2);  // cameras/d415.yaml
}

TEST(TaskTest, SplitListsTheShippedInstances) {
  // Three kitchens for training, two unseen ones for testing, each with all three tasks.
  EXPECT_EQ(Names(LoadTasks(kTasks, "train")),
            (std::vector<std::string>{"dishwasher_a", "dishwasher_b", "dishwasher_c", "door_a",
                                      "door_b", "door_c", "drawer_a", "drawer_b", "drawer_c"}));
  const std::vector<Task> test = LoadTasks(kTasks, "test");
  EXPECT_EQ(Names(test), (std::vector<std::string>{"dishwasher_d", "dishwasher_e", "door_d",
                                                   "door_e", "drawer_d", "drawer_e"}));
  for (const Task& t : test) {
    EXPECT_TRUE(t.kitchen.name() == "kitchen_d" || t.kitchen.name() == "kitchen_e") << t.name;
  }
}

// For every task, at yaw 0 (the gripper pointing along -y of B, fingers horizontal), the Stretch
// reaches within its joint limits: the handle with the object closed, the pre-contact point 10 cm
// back (+y) from it, the handle at the success position (for doors, on its arc) and the retract
// point 10 cm back from there. The values are printed; the IK is exact (1e-9 m, its own test).
TEST(TaskTest, HandleIsReachableAtYawZero) {
  const twin::RobotModel stretch = Stretch();
  const twin::StretchIk ik(stretch);
  const int q_x = stretch.joints()[stretch.JointIndex("translate_mobile_base")].q_index;
  const int q_lift = stretch.joints()[stretch.JointIndex("joint_lift")].q_index;
  const int q_arm = stretch.joints()[stretch.JointIndex("joint_arm")].q_index;
  std::printf("%-13s %-24s  base_x  lift    arm  (m; back: arm 10 cm back, +y of B)\n", "task",
              "point");
  for (const Task& t : LoadTasks(kTasks)) {
    SCOPED_TRACE(t.name);
    const Eigen::VectorXd q_start = StartPositions(t, stretch);
    const Eigen::Vector3d p_closed = HandlePosition_B(t, t.object_start);
    const Eigen::Vector3d p_success = HandlePosition_B(t, SuccessPosition(t));
    const Eigen::Vector3d back(0, kApproach_m, 0);
    const std::vector<std::pair<std::string, Eigen::Vector3d>> points = {
        {"handle (closed)", p_closed},
        {"pre-contact", p_closed + back},
        {"handle (success)", p_success},
        {"retract after success", p_success + back}};
    for (const auto& [what, p_BG] : points) {
      twin::GraspTarget target;
      target.p_BG = p_BG;
      const twin::IkSolution sol = ik.Solve(target, q_start);
      ASSERT_TRUE(sol.solved) << what << ": " << sol.reason;
      EXPECT_TRUE(sol.within_limits) << what << ": " << sol.reason;
      EXPECT_LT((ik.GraspOf(sol.q).p_BG - p_BG).norm(), 1e-9) << what;
      std::printf("%-13s %-24s %6.3f %6.3f %6.3f   p_BG (%.3f, %.3f, %.3f)\n", t.name.c_str(),
                  what.c_str(), sol.q[q_x], sol.q[q_lift], sol.q[q_arm], p_BG.x(), p_BG.y(),
                  p_BG.z());
    }
  }
}

// "The lift at the handle height, the arm mostly retracted": the start posture holds the grasp
// centre within 5 cm of the handle's height (lift values are written to 1 cm), with the arm out
// at most 0.15 m, so the approach is mostly the arm's extension.
TEST(TaskTest, StartPostureHoldsTheGripperAtTheHandleHeight) {
  const twin::RobotModel stretch = Stretch();
  const twin::StretchIk ik(stretch);
  for (const Task& t : LoadTasks(kTasks)) {
    const Eigen::VectorXd q = StartPositions(t, stretch);
    const double z_G = ik.GraspOf(q).p_BG.z();
    EXPECT_NEAR(z_G, HandlePosition_B(t, t.object_start).z(), 0.05) << t.name;
    EXPECT_LE(t.start_posture.at("joint_arm"), 0.15) << t.name;
  }
}

// The camera sees the handle (closed and at the success position) and the robot at its start
// posture (the grasp centre, the lift carriage and the base) in front of it and inside the image
// with a 10 px margin, through the task's own intrinsics and distortion; it stands 1.1-1.5 m from
// the handle, in front of the cabinets (y_W > 0.1 m: clear of the 2 cm counter overhang).
TEST(TaskTest, CameraSeesTheHandleAndTheRobot) {
  const twin::RobotModel stretch = Stretch();
  const int grasp = stretch.LinkIndex("link_grasp_center");
  const int lift = stretch.LinkIndex("link_lift");
  const int base = stretch.LinkIndex("base_link");
  for (const Task& t : LoadTasks(kTasks)) {
    SCOPED_TRACE(t.name);
    const std::vector<Pose> X_BL = stretch.ForwardKinematics(StartPositions(t, stretch));
    const Eigen::Vector3d p_closed = HandlePosition_B(t, t.object_start);
    const std::vector<std::pair<std::string, Eigen::Vector3d>> points = {
        {"handle (closed)", p_closed},
        {"handle (success)", HandlePosition_B(t, SuccessPosition(t))},
        {"grasp centre at the start", X_BL[grasp].translation()},
        {"lift carriage", X_BL[lift].translation()},
        {"base", X_BL[base] * stretch.links()[base].collisions.at(0).X_LS.translation()}};
    const Pose X_CB = t.X_BC.inverse();
    for (const auto& [what, p_B] : points) {
      const Eigen::Vector3d p_C = X_CB * p_B;
      EXPECT_GT(p_C.z(), 0.3) << what;
      const auto uv = t.camera.Project(p_C);
      ASSERT_TRUE(uv.has_value()) << what;
      EXPECT_TRUE(t.camera.InImage(*uv, 10.0))
          << what << " at (" << uv->x() << ", " << uv->y() << ") px";
    }
    const double distance = (t.X_BC.translation() - p_closed).norm();
    EXPECT_GE(distance, 1.1);
    EXPECT_LE(distance, 1.5);
    EXPECT_GT((t.X_WB * t.X_BC).translation().y(), 0.1);
  }
}

// The handle stays well inside the image while the object moves, so that the learner's video
// costs and the human-video prior see it and the hand on it in colour and in depth. The D415's
// aligned depth has no data in the left 40 px of a 640 px image (RgbdOptions::
// invalid_band_px_at_640), and a hand on the handle is a box about 40-50 px wide at the shipped
// 1.2-1.4 m (the simulated fist, 8.5-10 cm: human_demo.cc), so its middle must stay 40 + 20 = 60 px
// inside the edge for the whole hand to have depth. 60 px is asked at every edge (a camera may be
// turned either way; the band is on the left of the picture only). The motion is from object_start
// to 1.3x the success displacement (a person pulls past the success criterion: drawers 0.18-0.28
// m, doors 0.8-1.3 rad, dishwasher doors 0.9-1.3 rad), clamped to the joint's limits; the grasp
// point is projected through the task's camera with X_CW = (X_WB X_BC)^-1.
TEST(TaskTest, HandleStaysClearOfTheImageEdgesWhileTheObjectMoves) {
  constexpr double kInvalidDepthBand_px = 40.0;
  constexpr double kHandHalfWidth_px = 20.0;
  constexpr double kMargin_px = kInvalidDepthBand_px + kHandHalfWidth_px;
  constexpr int kSteps = 52;
  std::printf("%-13s  closest to an edge (px) over object_start .. 1.3x success\n", "task");
  for (const Task& t : LoadTasks(kTasks)) {
    SCOPED_TRACE(t.name);
    const twin::Joint& j = t.kitchen.joints()[t.kitchen.JointIndex(t.object_joint)];
    const double q_end =
        std::clamp(t.object_start + 1.3 * (SuccessPosition(t) - t.object_start), j.lower, j.upper);
    const Pose X_CW = (t.X_WB * t.X_BC).inverse();
    double closest = std::numeric_limits<double>::infinity();
    for (int s = 0; s <= kSteps; ++s) {
      const double q = t.object_start + (q_end - t.object_start) * s / kSteps;
      const Eigen::Vector3d p_C = X_CW * HandlePose_W(t, q).translation();
      ASSERT_GT(p_C.z(), 0.3) << "at " << q;
      const auto uv = t.camera.Project(p_C);
      ASSERT_TRUE(uv.has_value()) << "at " << q;
      EXPECT_TRUE(t.camera.InImage(*uv, kMargin_px))
          << "at " << q << ": (" << uv->x() << ", " << uv->y() << ") px";
      closest = std::min({closest, uv->x() + 0.5, t.camera.width_px - 0.5 - uv->x(), uv->y() + 0.5,
                          t.camera.height_px - 0.5 - uv->y()});
    }
    std::printf("%-13s  %5.1f\n", t.name.c_str(), closest);
  }
}

// A horizontal bar is grasped with the fingers closing vertically (wrist roll pi/2): the upper
// finger is then 5 cm above the grasp centre (6 cm to its top, with half its 2 cm thickness) and
// runs back under the counter top, which overhangs the fronts by 2 cm (to y_W = 0.02). So a bar's
// grasp point must sit well below the top's underside: 7.5 cm in the shipped kitchens
// (docs/kitchens-and-tasks.md), checked here at 7 cm. The counter top is the highest collision
// box of the kitchen's root link; the bar is the handle link's box that holds the grasp point,
// when its longest edge is at least twice its shortest, and horizontal when that edge is within
// 10 deg of horizontal (a vertical door bar is grasped with the fingers horizontal, a knob from
// the front). The handle is taken closed, where the gripper meets it.
bool IsHorizontalBar(const Task& t, const std::vector<Pose>& X_WL, double* grasp_z_W) {
  const int h = t.kitchen.LinkIndex(t.handle_link);
  const Pose& X_WH = X_WL[h];
  for (const twin::CollisionShape& s : t.kitchen.links()[h].collisions) {
    if (s.kind != twin::CollisionShape::Kind::kBox) continue;
    const Eigen::Vector3d p_S = s.X_LS.inverse() * Eigen::Vector3d::Zero();  // the grasp point
    if (((p_S.cwiseAbs() - 0.5 * s.size).array() > 0.005).any()) continue;
    int longest = 0;
    s.size.maxCoeff(&longest);
    if (s.size[longest] < 2.0 * s.size.minCoeff()) return false;  // a knob
    const Eigen::Vector3d edge_W = X_WH.linear() * s.X_LS.linear().col(longest);
    *grasp_z_W = X_WH.translation().z();
    return std::abs(edge_W.z()) <= std::sin(10.0 * M_PI / 180.0);
  }
  return false;
}

TEST(TaskTest, HorizontalBarsSitClearBelowTheCounterTop) {
  constexpr double kBelowTheTop_m = 0.07;
  int bars = 0;
  std::set<std::string> horizontal;
  for (const Task& t : LoadTasks(kTasks)) {
    SCOPED_TRACE(t.name);
    const twin::RobotModel& k = t.kitchen;
    const twin::Joint& j = k.joints()[k.JointIndex(t.object_joint)];
    const std::vector<Pose> X_WL =
        k.ForwardKinematics(KitchenPositions(t, std::clamp(0.0, j.lower, j.upper)));
    int root = -1;
    for (size_t i = 0; i < k.links().size(); ++i) {
      if (k.links()[i].parent_joint < 0) root = static_cast<int>(i);
    }
    ASSERT_GE(root, 0);
    // The counter top: the root link's box whose top face is highest; its underside and x extent.
    double top = -std::numeric_limits<double>::infinity(), underside = 0.0;
    Pose X_WT = Pose::Identity();
    Eigen::Vector3d half_T = Eigen::Vector3d::Zero();
    for (const twin::CollisionShape& s : k.links()[root].collisions) {
      if (s.kind != twin::CollisionShape::Kind::kBox) continue;
      const Pose X_WS = X_WL[root] * s.X_LS;
      const double reach = (X_WS.linear().row(2).cwiseAbs() * (0.5 * s.size))(0);
      if (X_WS.translation().z() + reach > top) {
        top = X_WS.translation().z() + reach;
        underside = X_WS.translation().z() - reach;
        X_WT = X_WS;
        half_T = 0.5 * s.size;
      }
    }
    double z_H = 0.0;
    if (!IsHorizontalBar(t, X_WL, &z_H)) continue;
    ++bars;
    horizontal.insert(t.name);
    // The top is above the bar: the bar's grasp point lies within its extent along the counter.
    const Eigen::Vector3d p_T = X_WT.inverse() * X_WL[k.LinkIndex(t.handle_link)].translation();
    EXPECT_LE(std::abs(p_T.x()), half_T.x()) << "the counter top does not reach over the handle";
    EXPECT_GE(underside - z_H, kBelowTheTop_m)
        << t.handle_link << "'s grasp point at z_W " << z_H << " m is " << 100.0 * (underside - z_H)
        << " cm below the counter top's underside (" << underside << " m)";
    std::printf("%-13s bar at z_W %.3f m, %.1f cm below the counter top's underside (%.3f m)\n",
                t.name.c_str(), z_H, 100.0 * (underside - z_H), underside);
  }
  // The classification works: kitchen A's drawer and dishwasher bars are horizontal bars, its
  // door's vertical bar and kitchen B's drawer knob are not.
  EXPECT_GT(bars, 0);
  EXPECT_TRUE(horizontal.count("drawer_a") && horizontal.count("dishwasher_a"));
  EXPECT_FALSE(horizontal.count("door_a") || horizontal.count("drawer_b"));
}

struct PosedBox {
  std::string link;
  Eigen::Vector3d half;
  Pose X_W;
};

// The collision boxes of a model's links (all, or those named in `only`) at q, in W = X_W0 · root.
std::vector<PosedBox> Boxes(const twin::RobotModel& model, const Eigen::VectorXd& q, const Pose& X_W0,
                       const std::set<std::string>& only = {}) {
  std::vector<PosedBox> out;
  const std::vector<Pose> X = model.ForwardKinematics(q);
  for (size_t i = 0; i < model.links().size(); ++i) {
    if (!only.empty() && !only.count(model.links()[i].name)) continue;
    for (const twin::CollisionShape& s : model.links()[i].collisions) {
      if (s.kind != twin::CollisionShape::Kind::kBox) continue;
      out.push_back({model.links()[i].name, 0.5 * s.size, X_W0 * X[i] * s.X_LS});
    }
  }
  return out;
}

// The robot at its start posture keeps the screen's 2 cm clearance from the closed kitchen, and its
// base and mast stay clear of the object opened to its upper limit (boxes against boxes, exact
// separating-axis test).
TEST(TaskTest, RobotStandsClearOfTheKitchen) {
  const twin::RobotModel stretch = Stretch();
  for (const Task& t : LoadTasks(kTasks)) {
    SCOPED_TRACE(t.name);
    const twin::Joint& j = t.kitchen.joints()[t.kitchen.JointIndex(t.object_joint)];
    const Eigen::VectorXd q_robot = StartPositions(t, stretch);
    const std::vector<PosedBox> robot = Boxes(stretch, q_robot, t.X_WB);
    const std::vector<PosedBox> base = Boxes(stretch, q_robot, t.X_WB, {"base_link", "link_mast"});
    ASSERT_EQ(base.size(), 2u);
    for (const auto& [positions, margin, robot_boxes] :
         {std::tuple{KitchenPositions(t, t.object_start), 0.02, &robot},
          std::tuple{KitchenPositions(t, j.upper), 0.0, &base}}) {
      for (const PosedBox& k : Boxes(t.kitchen, positions, Pose::Identity())) {
        for (const PosedBox& r : *robot_boxes) {
          EXPECT_TRUE(twin::BoxesSeparated(k.half, k.X_W, r.half, r.X_W, margin))
              << r.link << " meets " << k.link << " (margin " << margin << " m)";
        }
      }
    }
  }
}

// Over its whole range the object (its links and handle) touches nothing else of the kitchen: the
// fronts have 3 mm gaps and stand 2 mm proud of the carcass, so 1 mm of clearance is required
// (the physics can then keep collisions between the kitchen's links on without contacts at rest).
TEST(TaskTest, KitchenPartsMoveFreely) {
  for (const Task& t : LoadTasks(kTasks)) {
    SCOPED_TRACE(t.name);
    const twin::RobotModel& k = t.kitchen;
    const int joint = k.JointIndex(t.object_joint);
    const twin::Joint& j = k.joints()[joint];
    std::set<std::string> moving, fixed;
    for (size_t i = 0; i < k.links().size(); ++i) {
      bool below = false;
      for (int l = static_cast<int>(i); l >= 0 && !below;) {
        const int pj = k.links()[l].parent_joint;
        if (pj < 0) break;
        below = pj == joint;
        l = k.joints()[pj].parent_link;
      }
      (below ? moving : fixed).insert(k.links()[i].name);
    }
    ASSERT_TRUE(moving.count(t.handle_link));
    constexpr int kSteps = 18;
    for (int s = 0; s <= kSteps; ++s) {
      const double q = j.lower + (j.upper - j.lower) * s / kSteps;
      const Eigen::VectorXd positions = KitchenPositions(t, q);
      for (const PosedBox& a : Boxes(k, positions, Pose::Identity(), moving)) {
        for (const PosedBox& b : Boxes(k, positions, Pose::Identity(), fixed)) {
          EXPECT_TRUE(twin::BoxesSeparated(a.half, a.X_W, b.half, b.X_W, 0.001))
              << a.link << " meets " << b.link << " at " << q;
        }
      }
    }
  }
}

// The handle follows the joint: a drawer's handle moves by the displacement along the joint's
// axis; a door's keeps its distance from the hinge axis and turns by the angle about it (seeded
// random positions in the limits; 1e-12 m is rounding in a few pose products).
TEST(TaskTest, HandleFollowsTheObjectJoint) {
  std::mt19937_64 rng(4);
  for (const Task& t : LoadTasks(kTasks)) {
    SCOPED_TRACE(t.name);
    const twin::Joint& j = t.kitchen.joints()[t.kitchen.JointIndex(t.object_joint)];
    const Pose X_WJ = t.kitchen.ForwardKinematics(KitchenPositions(t, 0.0))[j.child_link];
    const Eigen::Vector3d axis_W = X_WJ.linear() * j.axis;
    const Eigen::Vector3d p0 = HandlePose_W(t, 0.0).translation() - X_WJ.translation();
    for (int i = 0; i < 20; ++i) {
      const double q = std::uniform_real_distribution<double>(j.lower, j.upper)(rng);
      const Eigen::Vector3d p = HandlePose_W(t, q).translation() - X_WJ.translation();
      if (j.type == twin::JointType::kPrismatic) {
        EXPECT_LT((p - p0 - q * axis_W).norm(), 1e-12);
      } else {
        EXPECT_LT((p - Eigen::AngleAxisd(q, axis_W) * p0).norm(), 1e-12);
      }
    }
    EXPECT_TRUE(HandlePose_W(t, 0.0).linear().isApprox(X_WJ.linear()));
  }
  // Positive positions open: a drawer comes out (+y of W), a door's handle swings out (+y), a
  // dishwasher's tips out and down.
  const Task drawer = LoadTaskYaml(kTasks / "drawer_a.yaml");
  const Task door = LoadTaskYaml(kTasks / "door_a.yaml");
  const Task dishwasher = LoadTaskYaml(kTasks / "dishwasher_a.yaml");
  EXPECT_NEAR((HandlePose_W(drawer, 0.2).translation() - HandlePose_W(drawer, 0).translation()).y(),
              0.2, 1e-12);
  EXPECT_GT(HandlePose_W(door, 0.5).translation().y(),
            HandlePose_W(door, 0).translation().y() + 0.1);
  const Eigen::Vector3d d =
      HandlePose_W(dishwasher, 0.6).translation() - HandlePose_W(dishwasher, 0).translation();
  EXPECT_GT(d.y(), 0.3);
  EXPECT_LT(d.z(), -0.1);
}

TEST(TaskTest, SuccessCriterion) {
  const Task t = LoadTaskYaml(kTasks / "drawer_a.yaml");
  EXPECT_EQ(t.success.joint_displacement_min, 0.15);
  EXPECT_EQ(SuccessPosition(t), 0.15);
  EXPECT_TRUE(IsSuccess(t, 0.15));
  EXPECT_TRUE(IsSuccess(t, 0.4));
  EXPECT_FALSE(IsSuccess(t, 0.149));
  EXPECT_EQ(LoadTaskYaml(kTasks / "door_a.yaml").success.joint_displacement_min, 0.5);
  EXPECT_EQ(LoadTaskYaml(kTasks / "dishwasher_a.yaml").success.joint_displacement_min, 0.6);
  EXPECT_THROW(HandlePose_W(t, 0.41), std::invalid_argument);  // beyond the 0.40 m of travel
}

// ---- Bad task files: every error names the file and the field. ----

class TaskFileErrorTest : public ::testing::Test {
 protected:
  // drawer_a.yaml with absolute paths, as (field, text) so that a test can replace or drop one.
  std::vector<std::pair<std::string, std::string>> fields_ = {
      {"type", "type: drawer"},
      {"split", "split: train"},
      {"kitchen", "kitchen: " + (kSource / "assets/kitchen/kitchen_a.urdf").string()},
      {"robot", "robot: " + (kSource / "assets/stretch/stretch.urdf").string()},
      {"object_joint", "object_joint: drawer_joint"},
      {"handle_link", "handle_link: drawer_handle"},
      {"goal", "goal: open"},
      {"success", "success: {joint_displacement_min: 0.15}"},
      {"X_WB", "X_WB: {translation: [-0.499, 0.835, 0.0], quaternion_xyzw: [0, 0, 0, 1]}"},
      {"X_BC",
       "X_BC: {translation: [0.95, -0.4, 1.5], "
       "quaternion_xyzw: [-0.650963, -0.601833, 0.314072, 0.339711]}"},
      {"camera", "camera: " + (kTasks / "cameras/d415.yaml").string()},
      {"start_posture", "start_posture: {joint_lift: 0.59, joint_arm: 0.05}"}};
  fs::path path_ = whirl::testing::UniqueTempPath("whirl_task_test") / "bad_task.yaml";

  void SetUp() override { fs::create_directories(path_.parent_path()); }
  void TearDown() override { fs::remove_all(path_.parent_path()); }

  // The file with `field` replaced by `text` (dropped when empty; appended when new), loaded;
  // returns the error message ("" when it loads).
  std::string ErrorWith(const std::string& field, const std::string& text) {
    std::ofstream out(path_);
    bool found = false;
    for (const auto& [name, line] : fields_) {
      if (name == field) {
        found = true;
        if (!text.empty()) out << text << "\n";
      } else {
        out << line << "\n";
      }
    }
    if (!found) out << text << "\n";
    out.close();
    try {
      LoadTaskYaml(path_);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }
  void ExpectError(const std::string& field, const std::string& text, const std::string& named,
                   const std::string& why) {
    const std::string e = ErrorWith(field, text);
    EXPECT_NE(e.find(path_.string()), std::string::npos) << e;
    EXPECT_NE(e.find("field '" + named + "'"), std::string::npos) << e;
    EXPECT_NE(e.find(why), std::string::npos) << e;
  }
};

TEST_F(TaskFileErrorTest, TheTemplateLoads) { EXPECT_EQ(ErrorWith("", ""), ""); }

TEST_F(TaskFileErrorTest, MissingField) {
  for (const char* field : {"type", "split", "kitchen", "robot", "object_joint", "handle_link",
                            "goal", "success", "X_WB", "X_BC", "camera", "start_posture"}) {
    ExpectError(field, "", field, "missing");
  }
  ExpectError("X_WB", "X_WB: {translation: [0, 0.8, 0]}", "X_WB.quaternion_xyzw", "missing");
}

TEST_F(TaskFileErrorTest, UnknownTaskTypeGoalSplitAndField) {
  ExpectError("type", "type: fridge", "type", "unknown task type");
  ExpectError("goal", "goal: wiggle", "goal", "unknown goal");
  ExpectError("split", "split: val", "split", "unknown split");
  const std::string e = ErrorWith("extra", "handel_link: drawer_handle");
  EXPECT_NE(e.find(path_.string() + ": unknown field 'handel_link'"), std::string::npos) << e;
}

TEST_F(TaskFileErrorTest, ObjectJointNotInTheKitchen) {
  ExpectError("object_joint", "object_joint: drawer_slide", "object_joint",
              "not a joint of kitchen 'kitchen_a'");
  // Fixed, and of the wrong kind for the task.
  ExpectError("object_joint", "object_joint: drawer_handle_joint", "object_joint",
              "is a fixed joint");
  ExpectError("object_joint", "object_joint: door_hinge", "object_joint",
              "a drawer task needs a prismatic joint");
}

TEST_F(TaskFileErrorTest, HandleLinkNotInTheKitchen) {
  ExpectError("handle_link", "handle_link: drawer_knob", "handle_link",
              "not a link of kitchen 'kitchen_a'");
  ExpectError("handle_link", "handle_link: door_handle", "handle_link",
              "does not move with the object joint 'drawer_joint'");
  // The counter does not move at all.
  ExpectError("handle_link", "handle_link: counter", "handle_link", "does not move with");
}

TEST_F(TaskFileErrorTest, StartPostureJointThatIsNotTheStretchs) {
  ExpectError("start_posture", "start_posture: {joint_lift: 0.59, joint_elbow: 0.3}",
              "start_posture", "joint 'joint_elbow' is not in robot 'stretch'");
  ExpectError("start_posture", "start_posture: {joint_lift: 1.5}", "start_posture",
              "outside its limits");
  ExpectError("start_posture", "start_posture: {translate_mobile_base: 0.2}",
              "start_posture.translate_mobile_base", "move the robot with X_WB");
  ExpectError("start_posture", "start_posture: {joint_lift: high}", "start_posture.joint_lift",
              "not a number");
}

TEST_F(TaskFileErrorTest, NonUnitQuaternion) {
  ExpectError("X_BC", "X_BC: {translation: [1, 0, 1.4], quaternion_xyzw: [0, 0, 0, 1.2]}", "X_BC",
              "not a unit quaternion");
  ExpectError("X_WB", "X_WB: {translation: [0, 0.8, 0], quaternion_xyzw: [0.1, 0, 0, 1]}", "X_WB",
              "not a unit quaternion");
  ExpectError("X_WB", "X_WB: {translation: [0, 0.8], quaternion_xyzw: [0, 0, 0, 1]}",
              "X_WB.translation", "list of 3 numbers");
  // A unit quaternion that tilts the base, and a base above the floor.
  ExpectError("X_WB", "X_WB: {translation: [0, 0.8, 0], quaternion_xyzw: [0.0998, 0, 0, 0.995]}",
              "X_WB", "off the floor");
  ExpectError("X_WB", "X_WB: {translation: [0, 0.8, 0.1], quaternion_xyzw: [0, 0, 0, 1]}", "X_WB",
              "off the floor");
}

TEST_F(TaskFileErrorTest, KitchenCameraAndSuccess) {
  ExpectError("kitchen", "kitchen: no_such_kitchen.urdf", "kitchen", "not found");
  ExpectError("kitchen", "kitchen: " + (kSource / "tests/twin/data/cycle.urdf").string(), "kitchen",
              "kinematic loop");
  ExpectError("camera", "camera: " + (kSource / "assets/stretch/stretch.urdf").string(), "camera",
              "does not load");
  ExpectError("camera",
              "camera: {width: 640, height: 480, fx: 615, fy: 615, cx: 320, cy: 240, "
              "distortion_model: plumb_bob}",
              "camera.distortion", "missing");
  ExpectError("camera",
              "camera: {width: 640, height: 480, fx: -615, fy: 615, cx: 320, cy: 240, "
              "distortion_model: plumb_bob, distortion: [0, 0, 0, 0, 0]}",
              "camera", "not a valid camera");
  ExpectError("camera",
              "camera: {width: 640, height: 480, fx: 615, fy: 615, cx: 320, cy: 240, "
              "distortion_model: equidistant, distortion: [0, 0, 0, 0, 0]}",
              "camera.distortion_model", "plumb_bob");
  ExpectError("success", "success: {joint_displacement_min: 0.5}", "success.joint_displacement_min",
              "outside its limits [0, 0.4] m");
  ExpectError("success", "success: {joint_displacement_min: 0}", "success.joint_displacement_min",
              "must be > 0");
  ExpectError("success", "success: {angle_min: 0.5}", "success.angle_min", "unknown field");
  ExpectError("demo", "demo: {hand: both}", "demo.hand", "R or L");
  ExpectError("demo", "demo: {seed: -3}", "demo.seed", "whole number");
  ExpectError("object_start", "object_start: 0.45", "object_start", "outside the limits");
}

TEST_F(TaskFileErrorTest, InlineCameraGoalCloseAndAModelPassedIn) {
  // A closing task starts open (its upper limit unless object_start says otherwise).
  fields_[6].second = "goal: close";
  fields_[10].second =
      "camera: {width: 640, height: 480, fx: 600, fy: 601, cx: 320, cy: 240, "
      "distortion_model: plumb_bob, distortion: [0.1, 0, 0, 0, 0]}";
  ASSERT_EQ(ErrorWith("object_start", "object_start: 0.3"), "");
  const Task t = LoadTaskYaml(path_);
  EXPECT_EQ(t.goal, TaskGoal::kClose);
  EXPECT_EQ(t.object_start, 0.3);
  EXPECT_NEAR(SuccessPosition(t), 0.15, 1e-15);
  EXPECT_TRUE(IsSuccess(t, 0.1));
  EXPECT_FALSE(IsSuccess(t, 0.2));
  EXPECT_EQ(t.camera.fy_px, 601);
  EXPECT_TRUE(t.camera_file.empty());
  // Checked against another robot, the Stretch's joint names are unknown.
  const twin::RobotModel other = twin::RobotModel::LoadUrdf(kSource / "tests/twin/data/three_link.urdf");
  try {
    LoadTaskYaml(path_, other);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path_.string() + ": field 'start_posture'"), std::string::npos) << m;
    EXPECT_NE(m.find("is not in robot"), std::string::npos) << m;
  }
}

TEST(TaskTest, LoadTasksRejectsAnUnknownSplitAndAFolderWithoutTasks) {
  EXPECT_THROW(LoadTasks(kTasks, "validation"), std::invalid_argument);
  EXPECT_THROW(LoadTasks(kTasks / "no_such_folder"), std::invalid_argument);
  try {
    LoadTasks(kSource / "assets/kitchen");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no task files"), std::string::npos) << e.what();
  }
}

TEST(TaskTest, RequireSameRobotNamesBothTaskFiles) {
  const std::vector<Task> tasks = LoadTasks(kTasks);
  for (const Task& t : tasks) EXPECT_NO_THROW(RequireSameRobot(tasks.front(), t, "fix"));
  // The same file by another path is the same robot.
  Task same = tasks.back();
  same.robot_urdf = kTasks / ".." / "stretch" / "." / "stretch.urdf";
  EXPECT_NO_THROW(RequireSameRobot(tasks.front(), same, "fix"));
  Task other = tasks.back();
  other.robot_urdf = kTasks / "other_stretch.urdf";
  try {
    RequireSameRobot(tasks.front(), other, "choose it with --robot");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(other.file.string()), std::string::npos) << what;
    EXPECT_NE(what.find(tasks.front().file.string()), std::string::npos) << what;
    EXPECT_NE(what.find("other_stretch.urdf"), std::string::npos) << what;
    EXPECT_NE(what.find("choose it with --robot"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace whirl::sim
