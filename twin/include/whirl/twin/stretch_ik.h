#pragma once
/// @file Inverse kinematics of the Stretch: a grasp-centre target (position in B plus the
/// gripper's yaw, pitch and roll relative to neutral, Ψ 9-11: docs/notation.md, "The action Ψ")
/// to base translation, lift, arm and wrist joints. The base rotation is held at its seed value
/// (the Stretch turns its base only between interactions). With the wrist angles fixed by the
/// orientation, the grasp centre moves linearly in base translation, lift and arm (three prismatic
/// joints with fixed axes), so the position is a 3x3 linear solve: exact, no iteration.

#include <string>

#include <Eigen/Core>

#include "whirl/twin/robot_model.h"

namespace whirl::twin {

struct GraspTarget {
  Eigen::Vector3d p_BG = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
};

struct IkSolution {
  /// False only when no joint values reach the target (a singular geometry or a non-finite
  /// target); the values may still lie outside the joint limits (`within_limits`).
  bool solved = false;
  bool within_limits = false;
  Eigen::VectorXd q;
  /// Why not solved, or which joint is out of its limits and by how much.
  std::string reason;
  std::string joint;
};

class StretchIk {
 public:
  /// Finds the Stretch's joints by name: translate_mobile_base, rotate_mobile_base, joint_lift,
  /// joint_arm (or joint_arm_l0..l3, which share the extension equally), joint_wrist_yaw,
  /// joint_wrist_pitch, joint_wrist_roll, and the link `grasp_link`. Throws
  /// std::invalid_argument naming what is missing.
  explicit StretchIk(const RobotModel& model, const std::string& grasp_link = "link_grasp_center");

  /// Joint values putting the grasp centre at the target, other joints as in `q_seed`.
  IkSolution Solve(const GraspTarget& target, const Eigen::VectorXd& q_seed) const;

  /// The grasp centre's target of a configuration (inverse of Solve).
  GraspTarget GraspOf(const Eigen::VectorXd& q) const;

  int grasp_link() const { return grasp_link_; }

 private:
  const RobotModel& model_;
  int grasp_link_ = -1;
  int q_base_x_ = -1, q_base_yaw_ = -1, q_lift_ = -1, q_yaw_ = -1, q_pitch_ = -1, q_roll_ = -1;
  std::vector<int> q_arm_;  // one or four positions sharing the extension
  std::vector<int> limited_joints_;
  void SetArm(Eigen::VectorXd& q, double extension) const;
};

}  // namespace whirl::twin
