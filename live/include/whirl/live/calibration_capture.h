#pragma once
/// @file Calibrating a kitchen live (`whirl calibrate capture --connect`, docs/live-training.md):
/// the robot moves the tag on its gripper through poses around where a person parked it, each
/// move screened in the twin first; at each pose the camera's colour and depth and the robot's
/// joints are captured and the tag looked for. Poses are added until the solver's own refusal
/// rules (SolveCameraToBase: too few frames, an undetermined direction of X_BC) accept the
/// frames, then the robot goes back where it started and the calibration dataset is written
/// whole (docs/file-formats.md) — or not at all.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "whirl/calibration/calibration_check.h"
#include "whirl/calibration/camera_to_base.h"
#include "whirl/calibration/dataset.h"
#include "whirl/calibration/tag_detector.h"
#include "whirl/live/camera_match.h"
#include "whirl/live/robot_session.h"

namespace whirl::live {

/// Poses around `q_home` for the tag to be seen from many directions: the wrist's yaw, pitch and
/// roll, the lift and the arm, and the base's rotation and travel; without a dex wrist (no
/// joint_wrist_pitch or joint_wrist_roll) larger base rotations and lift changes, which is what
/// makes X_BC observable there. Every pose within the joints' limits; seeded, reproducible.
std::vector<Eigen::VectorXd> PlanCalibrationPoses(const twin::RobotModel& model, const Eigen::VectorXd& q_home,
                                                  int count, std::uint64_t seed);

struct CalibrationCaptureOptions {
  calibration::TagConfig tag;
  calibration::TagDetectorOptions detector;
  /// Poses captured before the solver is first asked, then `round` more each time it refuses,
  /// up to `max_poses`.
  int first_round = 12;
  int round = 6;
  int max_poses = 40;
  std::uint64_t seed = 0;
  /// The refusal rules that say when the frames are enough.
  calibration::SolverOptions solver;
  MoveOptions move;
  bool IsValid(std::string* why) const;
};

struct CalibrationCapture {
  calibration::CameraModel camera;  // the robot's capture camera
  calibration::TagConfig tag;
  std::vector<LiveFrame> frames;    // those with the tag seen, the first at the start posture
  /// Per pose not captured or not used: why (the screen's verdict, the tag not seen).
  std::vector<std::string> skipped;
  int poses_tried = 0;
  calibration::CalibrationResult solution;  // the solver's, on `frames`
};

/// Runs the capture with the robot where a person parked it (the tag in view). Throws
/// std::invalid_argument when the tag is not in view at the start ("no tag ..."),
/// std::runtime_error when the solver still refuses after max_poses (its reason) or the robot
/// stopped on a move (a contact: something is in the way), link::LinkLost when the robot is
/// lost. `log` receives a line per pose.
CalibrationCapture CaptureCalibration(link::LinkRobot& robot, const twin::RobotModel& model,
                                      const twin::StretchIk& ik, const twin::SafetyFilter& filter,
                                      const CalibrationCaptureOptions& options,
                                      const std::function<void(const std::string&)>& log = {});

struct LiveCheckOptions {
  calibration::TagConfig tag;
  calibration::TagDetectorOptions detector;
  /// Poses around where the robot is (PlanCalibrationPoses with `seed`): `poses` first, then
  /// more, `round` at a time, while the check is inconclusive, up to `max_poses`.
  int poses = 6;
  int round = 3;
  int max_poses = 24;
  std::uint64_t seed = 1;
  MoveOptions move;
  calibration::CheckLimits limits;
  CameraTolerance camera;
};

/// Re-checks a calibration live (`whirl calibrate check --connect`, the live training's gate):
/// the robot's camera must be the calibration's (std::invalid_argument naming
/// `calibration_file`); the tag is observed at screened poses around where the robot is until
/// CheckCalibration's verdict is not inconclusive (or max_poses), and the robot goes back. Throws std::invalid_argument when the tag is
/// not in view at the start, what CheckCalibration throws with fewer than 3 frames.
calibration::CalibrationCheck CheckCalibrationLive(link::LinkRobot& robot, const twin::RobotModel& model,
                                                   const twin::StretchIk& ik, const twin::SafetyFilter& filter,
                                                   const calibration::StoredCalibration& calibration,
                                                   const std::string& calibration_file, const LiveCheckOptions& options,
                                                   const std::function<void(const std::string&)>& log = {});

/// Writes the dataset (camera.yaml, tag.yaml, samples.jsonl with each frame's joints,
/// frames/NNN.png, depth/NNN.png) into `folder`, which must not exist: written beside it and
/// renamed when complete, so that a failure leaves nothing. Throws std::invalid_argument when
/// `folder` exists, std::runtime_error naming a file that cannot be written.
void WriteCalibrationDataset(const CalibrationCapture& capture, const twin::RobotModel& model,
                             const std::filesystem::path& folder);

}  // namespace whirl::live
