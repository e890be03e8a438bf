#pragma once
/// @file One trial of the human prior in the simulated kitchen (docs/simulated-kitchen.md,
/// "The prior study"): a simulated demonstration of a task (sim/human_demo.h) → the prior,
/// extracted exactly as from a real video (detections + depth + camera + the kitchen's
/// calibration) → its waypoints against the demonstration's truth → Ψ screened in the twin's
/// scene built from a simulated depth frame lifted through the same calibration → executed in
/// the kitchen's physics → success by the task's criterion.

#include <cstdint>
#include <optional>
#include <string>

#include "whirl/prior/prior.h"
#include "whirl/prior/reach.h"
#include "whirl/sim/execution_error.h"
#include "whirl/sim/human_demo.h"
#include "whirl/sim/physics.h"
#include "whirl/sim/task.h"
#include "whirl/twin/config.h"
#include "whirl/twin/screen.h"
#include "whirl/twin/stretch_ik.h"

namespace whirl::sim {

struct PriorTrialOptions {
  SimHumanOptions human;
  prior::PriorOptions prior;
  /// Scene, trajectory and screen of the dry-run (defaults: assets/config/screen.yaml).
  twin::DryRunConfig dry_run;
  PhysicsOptions physics;
  /// The robot's execution error, seeded by (execution.seed, the trial's seed).
  ExecutionErrorOptions execution;
  /// Screen Ψ before executing it (as the real system must); false executes every prior.
  bool screen = true;
  /// Keep Ψ within the robot's reach (KeepWithinReach) before screening, as `whirl prior` does.
  bool keep_within_reach = true;
  prior::ReachOptions reach;
};

struct PriorTrial {
  std::string task;
  std::uint64_t seed = 0;
  /// False when the prior could not be extracted (`prior_error` says why: e.g. no contact).
  bool prior_ok = false;
  std::string prior_error;
  prior::HumanPrior prior;
  HumanDemoTruth truth;
  /// |w - h| per waypoint against the truth (m), and the contact frames' errors (frames).
  double error_interaction_m = NAN;
  double error_mid_m = NAN;
  double error_end_m = NAN;
  int frame_error_interaction = 0;
  int frame_error_end = 0;
  /// The angle between the gripper's closing axis at Ψ's orientation and the true knuckle line
  /// (the bar) (rad): near π/2 the fingers close across it.
  double closing_to_bar_rad = NAN;
  /// The screen's verdict (ok when not screened); executed when it passed (or screening is off).
  twin::Verdict verdict;
  bool executed = false;
  EpisodeOutcome outcome;
  bool success = false;
};

/// Runs one trial; never throws for a prior that cannot be extracted (recorded in the result).
/// `X_BC` is the kitchen's one calibration — what a lab's calibration.yaml holds; in the
/// simulated kitchen the AprilTag estimate (CalibrateSimTask, sim/setup.h): the prior is
/// extracted through it and the twin's scene lifted through it. Throws std::invalid_argument for
/// invalid options.
PriorTrial RunPriorTrial(const Task& task, const twin::RobotModel& robot,
                         const twin::StretchIk& ik, std::uint64_t seed, const Pose& X_BC,
                         const PriorTrialOptions& options = {});

}  // namespace whirl::sim
