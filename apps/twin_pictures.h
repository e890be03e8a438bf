#pragma once
// PNG pictures of the twin: the robot model, and dry-runs (top-down view, camera view).

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "whirl/calibration/camera_model.h"
#include "whirl/twin/robot_model.h"
#include "whirl/twin/scene.h"
#include "whirl/twin/screen.h"
#include "whirl/twin/trajectory.h"

namespace whirl::apps {

void DrawRobotPicture(const twin::RobotModel& robot, const Eigen::VectorXd& q, const std::string& path);

struct DryRunCamera {
  cv::Mat image;
  calibration::CameraModel camera;
  Eigen::Isometry3d X_BC;
};

/// Writes `dir`/dry_run_top.png (and dry_run_camera.png with a camera); returns the paths.
std::vector<std::string> DrawDryRunPictures(const twin::RobotModel& robot, const Eigen::VectorXd& q0,
                                            const twin::Scene& scene,
                                            const std::vector<twin::Trajectory>& trajectories,
                                            const std::vector<twin::Verdict>& verdicts,
                                            const std::optional<DryRunCamera>& camera,
                                            const std::string& dir);

/// The colour (BGR) of a verdict's reason, shared by the pictures and their legends.
cv::Scalar VerdictColour(const std::string& reason);

}  // namespace whirl::apps
