#pragma once
/// @file Where the simulated Stretch's joints end up against where they were commanded
/// (docs/simulated-kitchen.md, "The robot's execution error"). The Stretch's lift, arm and base
/// are closed-loop steppers; Hello Robot gives their absolute moves a resolution "on the order of
/// 2–6 mm depending on the joint", the lift and the telescoping arm "consistent", the base's
/// motion varying with the floor (Hello Robot forum, "Base motion replay", 2020). So each move of
/// a trajectory ends within half its joint's resolution of the commanded position, and the error
/// changes along the move from the previous move's end to this one's. The wrist's Dynamixel
/// servos (0.088° per encoder tick) and the gripper are taken as exact.

#include <cstdint>
#include <map>
#include <string>

#include "whirl/twin/robot_model.h"
#include "whirl/twin/trajectory.h"

namespace whirl::sim {

struct ExecutionErrorOptions {
  bool enabled = true;
  /// Per joint name: the resolution of an absolute move (m or rad); a move ends uniformly within
  /// ± half of it. Joints not named (and joints the model lacks) are exact. The lift and arm at
  /// the lower end of Hello Robot's 2–6 mm, the base at its upper end (its wheels slip on the
  /// floor; the lift and arm "execute consistent motions").
  std::map<std::string, double> resolution = {
      {"joint_lift", 0.002}, {"joint_arm", 0.002}, {"translate_mobile_base", 0.006}};
  /// Mixed with the episode's seed by the callers (SimulatedRobot, RunPriorTrial, `whirl sim run`).
  std::uint64_t seed = 0;
  bool IsValid(std::string* why) const;
};

/// The trajectory as the robot executes it: every step's q moved by the execution error, within
/// the joints' limits (stretch_body clamps to its soft limits). A move ends at each segment's end
/// and at each of `commanded.waypoints` that a step reaches; steps that do not move keep the
/// error they had. The first step is exact (the robot starts where its encoders say). Timing,
/// gripper commands, p_BG (the commanded grasp centre) and the waypoints are unchanged.
/// Deterministic in (options.seed, seed); with options.enabled false, returns `commanded`.
/// Throws std::invalid_argument for invalid options.
twin::Trajectory WithExecutionError(const twin::RobotModel& model, const twin::Trajectory& commanded,
                              const ExecutionErrorOptions& options, std::uint64_t seed);

}  // namespace whirl::sim
