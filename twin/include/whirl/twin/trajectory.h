#pragma once
/// @file The one function that turns Ψ into a time-stamped joint trajectory (docs/notation.md,
/// "The trajectory"). The twin's screen and every robot execute this same trajectory:
///   1. from the start posture, move (in joint space) to a pre-contact pose `approach_m` back from
///      w_interaction along the gripper's pointing direction, gripper open, wrist at Ψ's angles;
///   2. move in a straight line to w_interaction; close the gripper if Ψ[12] >= 0.5;
///   3. move w_interaction -> w_mid -> w_end in straight lines;
///   4. open the gripper, retract `retract_m` along the pointing direction — less where that would
///      take a joint past its limit while w_end is within them (stretch_body clamps commands to
///      the soft limits: the arm fully in) — and return to the start.
/// Steps are at most `max_step_m` of grasp-centre (and prismatic-joint) motion and `max_step_rad`
/// of revolute motion; each step's duration follows the joints' default speeds.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "whirl/twin/action.h"
#include "whirl/twin/robot_model.h"
#include "whirl/twin/stretch_ik.h"

namespace whirl::twin {

struct TrajectoryOptions {
  double approach_m = 0.10;
  double retract_m = 0.10;
  double max_step_m = 0.01;
  double max_step_rad = 2.0 * M_PI / 180.0;
  /// Time to close or open the gripper (s).
  double gripper_s = 1.0;
  /// Default speeds by joint name (m/s, rad/s; docs/notation.md,
  /// "The Stretch's joints and speeds"); joints not named use fallback_speed.
  std::map<std::string, double> speeds = {
      {"translate_mobile_base", 0.12}, {"rotate_mobile_base", 0.5}, {"joint_lift", 0.11},
      {"joint_arm", 0.14},            {"joint_arm_l0", 0.035},     {"joint_arm_l1", 0.035},
      {"joint_arm_l2", 0.035},        {"joint_arm_l3", 0.035},     {"joint_wrist_yaw", 2.0},
      {"joint_wrist_pitch", 2.0},     {"joint_wrist_roll", 2.0}};
  double fallback_speed = 0.5;
  /// The base's speed rule (docs/notation.md, "The Stretch's joints and speeds"): the base may go
  /// 0.1 m/s at most unless the lift is below 0.3 m, the arm below 0.03 m and the wrist stowed.
  /// Timing slows the base to this whenever the lift or the arm is at or above its threshold.
  double base_speed_unstowed = 0.1;

  bool IsValid(std::string* why) const;
};

enum class Segment { kToPreContact = 1, kApproach = 2, kInteraction = 3, kRetract = 4 };

struct TrajectoryStep {
  double t_s = 0.0;
  Eigen::VectorXd q;
  Segment segment = Segment::kToPreContact;
  bool gripper_closed = false;
  /// The grasp centre's commanded position (m, B).
  Eigen::Vector3d p_BG = Eigen::Vector3d::Zero();
  /// True at the contact (the gripper's closing and opening) and throughout segment 3; the screen
  /// also applies its contact zone to the last contact_radius_m of segment 2.
  bool contact_allowed = false;
};

struct Trajectory {
  std::vector<TrajectoryStep> steps;
  /// The Cartesian waypoints: pre-contact, w_interaction, w_mid, w_end, retract point.
  std::vector<Eigen::Vector3d> waypoints;
  Eigen::Vector3d w_interaction = Eigen::Vector3d::Zero();
  /// Set when the IK has no solution at some step; `steps` then ends before it.
  std::optional<std::string> ik_failure;
  int ik_failure_step = -1;
  double duration_s() const { return steps.empty() ? 0.0 : steps.back().t_s; }
};

/// Ψ -> trajectory from `q_start`. Steps may lie outside joint limits (the screen reports them);
/// only an IK without solution stops the trajectory.
Trajectory MakeTrajectory(const RobotModel& model, const StretchIk& ik,
                          const Eigen::VectorXd& q_start, const Psi& psi,
                          const TrajectoryOptions& options = {});

/// A joint-space move from `from` to `to`, the gripper open and no contact allowed, subdivided to
/// the options' step limits at their speeds (the base's speed rule included): how the live
/// sessions move the robot between the postures they capture at (calibration poses, back to a
/// start). Screened like any trajectory. Throws std::invalid_argument for vectors of the wrong size.
Trajectory MakeJointMove(const RobotModel& model, const StretchIk& ik, const Eigen::VectorXd& from,
                         const Eigen::VectorXd& to, const TrajectoryOptions& options = {});

/// Back from where the robot stopped, perhaps touching something (a guarded stop at a handle): the
/// gripper opens and the arm comes in by up to `retract_m` (not past `to`'s arm) with the contact
/// zone around where the gripper stopped — what a sample's own retract is allowed — then a joint
/// move to `to`. Screened like any trajectory.
Trajectory MakeReturnMove(const RobotModel& model, const StretchIk& ik, const Eigen::VectorXd& from,
                          const Eigen::VectorXd& to, const TrajectoryOptions& options = {});

/// The speeds TrajectoryOptions gives each configuration position (m/s, rad/s).
Eigen::VectorXd DefaultSpeeds(const RobotModel& model, const TrajectoryOptions& options);

}  // namespace whirl::twin
