#pragma once
/// @file `whirl sim calibration`: a calibration dataset rendered in the simulated kitchen — an
/// AprilTag on top of the Stretch's gripper, seen by the task's camera at X_BC while the robot
/// moves through Stretch poses (lift, arm, base, dex wrist) — with the true X_BC and X_MT, so that
/// `whirl calibrate solve` can be checked against the true camera pose.

#include <cstdint>
#include <filesystem>

#include "whirl/calibration/tag_detector.h"
#include "whirl/sim/task.h"
#include "whirl/twin/robot_model.h"

namespace whirl::sim {

struct SimCalibrationOptions {
  int poses = 20;
  std::uint64_t seed = 0;
  calibration::TagFamily family = calibration::TagFamily::kTag36h11;
  int tag_id = 0;
  /// Edge of the black square (m); the gripper's top face is 7.4 cm wide.
  double tag_size_m = 0.05;
  /// The link the tag is glued to, and where (X_MT: on the top face of the gripper body, facing up).
  std::string mount_link = "link_gripper";
  bool depth = true;

  bool IsValid(std::string* why) const;
};

struct SimCalibrationTruth {
  Pose X_BC;
  Pose X_MT;
  int frames = 0;
  int attempts = 0;
};

/// Renders the dataset into `folder` (camera.yaml, tag.yaml, samples.jsonl, frames/, depth/,
/// ground_truth.yaml). Poses are drawn until `poses` have the tag facing the camera, fully in the
/// image and unoccluded, without self-collision. Throws std::runtime_error when too few are found.
SimCalibrationTruth WriteSimCalibrationDataset(const Task& task, const twin::RobotModel& robot,
                                               const SimCalibrationOptions& options,
                                               const std::filesystem::path& folder);

}  // namespace whirl::sim
