#pragma once
/// @file The scene of a kitchen, live (`whirl scene --connect`, and the live training's gate):
/// one depth frame captured at the robot's posture now, checked to come from the calibrated
/// camera, lifted into B through the calibration, and the robot's own points removed at the
/// joints the robot reported with the frame.

#include <string>

#include "whirl/calibration/camera_to_base.h"
#include "whirl/calibration/depth_lifting.h"
#include "whirl/live/camera_match.h"
#include "whirl/live/robot_session.h"
#include "whirl/twin/scene.h"

namespace whirl::live {

struct LiveSceneOptions {
  twin::SceneOptions scene;
  calibration::LiftOptions lift;
  CameraTolerance camera;
};

struct LiveScene {
  LiveFrame frame;  // what the camera saw, and the joints
  twin::Scene scene;
};

/// Throws std::invalid_argument when the robot's camera is not the calibration's (naming
/// `calibration_file` and the field) or the robot sends no depth; what CaptureFrame throws.
LiveScene CaptureScene(link::LinkRobot& robot, const twin::RobotModel& model,
                       const calibration::StoredCalibration& calibration, const std::string& calibration_file,
                       const LiveSceneOptions& options = {});

}  // namespace whirl::live
