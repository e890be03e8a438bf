#pragma once
/// @file The twin's values on the wire (docs/robot-link.md, "Payloads"): a screened trajectory as
/// the execute's `trajectory` (the model's joints and a `gripper` joint, 0 open and 1 closed),
/// with the optional `sim` fields that only a simulated robot reads, and back; the camera model
/// as camera_info fields; images as PNG.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>

#include "whirl/calibration/camera_model.h"
#include "whirl/link/protocol.h"
#include "whirl/twin/robot_model.h"
#include "whirl/twin/trajectory.h"

namespace whirl::link {

/// The robot's description from the model: each joint with positions (its URDF limits, null
/// when unbounded, and its URDF maximum speed) and the gripper. Throws std::invalid_argument
/// naming a joint without a finite maximum speed.
RobotDescription DescribeModel(const twin::RobotModel& model, const nlohmann::json& camera);

/// The trajectory's points: t and q (the model's joints in DescribeModel's order, then the gripper).
JointTrajectory ToWire(const twin::RobotModel& model, const twin::Trajectory& trajectory);

/// What a simulated robot reads besides the points and a real robot ignores: the episode's seed
/// and the twin's labels of each step (segment, commanded grasp centre, contact) and the
/// waypoints, so that the simulator's execution error ends each move where the twin's segments
/// end (sim/execution_error.h).
nlohmann::json SimFields(const twin::Trajectory& trajectory, std::uint64_t episode_seed);

/// Back to the twin's trajectory (the simulator's side): the points in `wire`, with the labels
/// of `sim` when it has them (without: one segment, no waypoints). Joints the wire omits keep
/// `q_default`. Throws std::invalid_argument naming the field of `sim` at fault.
twin::Trajectory FromWire(const twin::RobotModel& model, const JointTrajectory& wire, const nlohmann::json& sim,
                          const Eigen::VectorXd& q_default);

/// The model's positions from a reading of the joints `names` (the gripper, and joints the
/// model lacks, dropped; the model's joints not named at 0 within their limits).
Eigen::VectorXd ModelPositions(const twin::RobotModel& model, const std::vector<std::string>& names,
                               const std::vector<double>& reading);
/// A reading in DescribeModel's order from the model's positions and the gripper.
std::vector<double> WirePositions(const twin::RobotModel& model, const Eigen::VectorXd& q, bool gripper_closed);

/// camera_info fields (image_width, image_height, camera_matrix, distortion_model,
/// distortion_coefficients) and back; the reader throws std::invalid_argument naming the field.
nlohmann::json CameraInfoJson(const calibration::CameraModel& camera);
calibration::CameraModel CameraFromInfoJson(const nlohmann::json& j);

/// PNG (lossless; compression level 1 for speed). Colour is CV_8UC3 BGR, depth CV_16UC1 mm.
std::string EncodePng(const cv::Mat& image);
/// Decodes and checks the type (CV_8UC3 or CV_16UC1); throws std::invalid_argument naming `what`.
cv::Mat DecodePng(const std::string& bytes, int type, const std::string& what);

}  // namespace whirl::link
