#pragma once
/// @file The screen (docs/notation.md, "What makes a sample safe"; in full: docs/twin.md,
/// "Screen"): a sample executes only if its whole trajectory passes, in this order: `workspace` (a
/// waypoint outside the configured box), `ik` (no joint solution), `joint_limit`, `velocity`,
/// `self_collision`, `scene_collision` (any robot link closer than the clearance to the scene).
/// Gripper links may touch the scene only inside the contact zone: within `contact_radius_m` of
/// w_interaction at the end of segment 2 and throughout segment 3, where the object also moves
/// with the hand (within the radius of the grasp centre).
/// Deterministic: the same inputs give the same verdict.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "whirl/twin/robot_model.h"
#include "whirl/twin/scene.h"
#include "whirl/twin/trajectory.h"

namespace whirl::twin {

struct ScreenOptions {
  /// Where the trajectory's waypoints may lie (B, m).
  Eigen::AlignedBox3d workspace_B{Eigen::Vector3d(-1.5, -1.6, 0.03), Eigen::Vector3d(1.5, 0.6, 1.5)};
  /// Smallest allowed distance between a robot link and a scene obstacle (m).
  double clearance_m = 0.02;
  /// Smallest allowed distance between two robot links that are not adjacent (m).
  double self_clearance_m = 0.005;
  double contact_radius_m = 0.12;
  /// The gripper is every link below this joint's child.
  std::string gripper_root_joint = "joint_wrist_roll";
  /// Maximum speeds by joint name (docs/notation.md, "The Stretch's joints and speeds"); joints
  /// not named are not limited.
  std::map<std::string, double> max_speeds = {
      {"translate_mobile_base", 0.3}, {"rotate_mobile_base", 1.0}, {"joint_lift", 0.15},
      {"joint_arm", 0.4},            {"joint_wrist_yaw", 6.0},    {"joint_wrist_pitch", 3.0},
      {"joint_wrist_roll", 4.5}};
  /// The base's speed rule (docs/notation.md, "The Stretch's joints and speeds"): 0.1 m/s for the
  /// base unless lift < 0.3 m and arm < 0.03 m (the published rule also asks the wrist stowed;
  /// whirl leaves the wrist out).
  double base_speed_unstowed = 0.1;

  bool IsValid(std::string* why) const;
};

struct Verdict {
  bool ok = true;
  /// "ok", "workspace", "ik", "joint_limit", "velocity", "self_collision", "scene_collision".
  std::string reason = "ok";
  int step = -1;
  /// The link involved (for self_collision, "a/b"); the joint for joint_limit and velocity.
  std::string link;
  /// For scene_collision: the centre of the obstacle involved (the box of the points measured in
  /// its voxel; B), and the link's distance to that box (m; negative when they overlap). For
  /// self_collision: the links' distance.
  std::optional<Eigen::Vector3d> obstacle_B;
  std::optional<double> distance_m;
  std::string detail;
};

class Screen {
 public:
  /// Prepares the robot's collision geometry and the self-collision pairs: adjacent links and
  /// pairs that touch in every one of 200 seeded random configurations (built-in overlaps, like
  /// the telescoping arm) are not checked. Keeps references to `robot` and `scene`.
  Screen(const RobotModel& robot, const Scene& scene, const ScreenOptions& options = {});
  ~Screen();
  Screen(const Screen&) = delete;
  Screen& operator=(const Screen&) = delete;

  Verdict Check(const Trajectory& trajectory) const;

  /// One configuration's collision check (self, then scene); for benchmarks and tools. `step`
  /// gives the contact-zone context (nullptr: no contact allowed).
  Verdict CheckConfiguration(const Eigen::VectorXd& q, const TrajectoryStep* step,
                             const Eigen::Vector3d& w_interaction) const;
  /// Each half of CheckConfiguration alone (forward kinematics included).
  Verdict CheckSelfCollision(const Eigen::VectorXd& q) const;
  Verdict CheckSceneCollision(const Eigen::VectorXd& q, const TrajectoryStep* step,
                              const Eigen::Vector3d& w_interaction) const;

  /// Pairs of link indices checked for self-collision.
  const std::vector<std::pair<int, int>>& self_pairs() const { return self_pairs_; }

 private:
  struct Impl;
  // Both use the link poses of the last ForwardKinematics into impl_->X_BL.
  Verdict SelfCollisionAtCurrentPose() const;
  Verdict SceneCollisionAtCurrentPose(const TrajectoryStep* step,
                                      const Eigen::Vector3d& w_interaction) const;
  const RobotModel& robot_;
  const Scene& scene_;
  ScreenOptions options_;
  std::unique_ptr<Impl> impl_;
  std::vector<std::pair<int, int>> self_pairs_;
};

}  // namespace whirl::twin
