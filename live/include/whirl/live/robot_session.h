#pragma once
/// @file What every live session does with the robot over the link (docs/live-training.md): move
/// it between postures with screened joint moves, and capture a colour + depth frame with the
/// joints it was taken at. Nothing moves the robot here without the twin's screen passing it.

#include <map>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>

#include "whirl/link/client.h"
#include "whirl/twin/robot.h"
#include "whirl/twin/robot_model.h"
#include "whirl/twin/stretch_ik.h"
#include "whirl/twin/trajectory.h"

namespace whirl::live {

/// One `capture`: the frames as the robot sent them (PNG) and decoded, the joints (joint name ->
/// m or rad, the gripper included) and the model's positions, the robot's clock, and any fields
/// the robot added (a simulator's "sim").
struct LiveFrame {
  std::string colour_png, depth_png;
  cv::Mat colour_bgr;  // CV_8UC3
  cv::Mat depth_mm;    // CV_16UC1; empty when the robot sent no depth
  std::map<std::string, double> joints;
  Eigen::VectorXd q;
  double t_s = 0.0;
  nlohmann::json extra = nlohmann::json::object();
};

/// Captures one frame now. Throws link::LinkLost when the robot does not answer, and
/// std::runtime_error naming the field when its reply is malformed or refused, or its frames are
/// not the camera's size.
LiveFrame CaptureFrame(link::LinkRobot& robot, const twin::RobotModel& model);

/// The model's joints at `q` (joint name -> m or rad), as joints.yaml and samples.jsonl hold them.
std::map<std::string, double> JointMap(const twin::RobotModel& model, const Eigen::VectorXd& q);

/// The robot's posture now, from the state stream (throws link::LinkLost).
Eigen::VectorXd PostureNow(link::LinkRobot& robot);

/// Why a move did not happen or did not end where it should.
class MoveRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The move failed the twin's screen: nothing was sent to the robot.
class MoveScreenedOut : public MoveRefused {
 public:
  using MoveRefused::MoveRefused;
};

struct MoveOptions {
  twin::TrajectoryOptions trajectory;
  /// Where the move must end: within this of the target (m for prismatic, rad for revolute).
  double arrival_tolerance = 0.02;
  /// The robot may have stopped touching something: leave first (twin::MakeReturnMove).
  bool leave_contact = false;
};

/// Moves the robot from where it is to `q_target` by a joint move (twin::MakeJointMove) that the
/// twin's screen passed. Throws MoveScreenedOut with the screen's reason (what, where, which link)
/// when it fails the screen, when the robot refuses it or stops on the way (its reason), or when
/// it ends off the target; link::LinkLost when the robot is lost.
void MoveTo(link::LinkRobot& robot, const twin::RobotModel& model, const twin::StretchIk& ik,
            const twin::SafetyFilter& filter, const Eigen::VectorXd& q_target, const MoveOptions& options = {},
            const std::string& what = "the move");

/// "reason at link (detail), step k": the screen's verdict in a line.
std::string DescribeVerdict(const twin::Verdict& verdict);

}  // namespace whirl::live
