#pragma once
/// @file The simulated Stretch behind the learner's Robot interface (twin/robot.h): Bullet
/// physics (sim/physics.h), the execution error (sim/execution_error.h) and the kitchen's camera
/// (sim/kitchen_view.h).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "whirl/calibration/camera_model.h"
#include "whirl/sim/calibration_views.h"
#include "whirl/sim/execution_error.h"
#include "whirl/sim/kitchen_view.h"
#include "whirl/sim/physics.h"
#include "whirl/sim/rgbd_camera.h"
#include "whirl/sim/task.h"
#include "whirl/twin/robot.h"
#include "whirl/twin/robot_model.h"

namespace whirl::sim {

struct SimulatedRobotOptions {
  /// Frames every frame_period_s (and the last), rendered at `scale` of the task's camera.
  double frame_period_s = 0.5;
  double scale = 0.25;
  double settle_s = 0.5;
  PhysicsOptions physics;
  /// How far the joints end from the commanded ones; the seed is mixed with the episode's.
  ExecutionErrorOptions execution;
  /// Rendering (D415-like depth and colour noise); the seed is mixed with the episode's.
  RgbdOptions rgbd;
  /// The calibration tag on the gripper, in every frame (a lab that left the card on).
  std::optional<TagCard> tag_card;
  bool IsValid(std::string* why) const;
};

/// The simulated Stretch in the task's simulated kitchen: Bullet physics (sim/physics.h) and the
/// kitchen camera (sim/kitchen_view.h). Each Execute starts from the kitchen closed (object_start)
/// and the robot at the task's start posture, and follows the trajectory with the execution
/// error of sim/execution_error.h. Deterministic: the frames' noise comes from
/// (options.rgbd.seed, episode_seed, frame), the execution error from (options.execution.seed,
/// episode_seed).
class SimulatedRobot : public twin::Robot, public twin::SuccessJudge {
 public:
  /// Keeps references to `task` and `robot`.
  SimulatedRobot(const Task& task, const twin::RobotModel& robot,
                 const SimulatedRobotOptions& options = {});
  std::string name() const override { return "simulated:" + task_.name; }
  twin::RobotVideo Execute(const twin::ScreenedTrajectory& trajectory, std::uint64_t episode_seed) override;
  /// Execute's episode for a trajectory the robot side received (`whirl sim serve`,
  /// sim/served_stretch.h): a robot executes what it is sent; the screen is the learner's. The
  /// kitchen starts at `*q_kitchen_start` when given (nobody reset it since the last episode).
  twin::RobotVideo Play(const twin::Trajectory& trajectory, std::uint64_t episode_seed,
                        const Eigen::VectorXd* q_kitchen_start = nullptr);
  /// The kitchen at the last frame of the last episode (task.kitchen's configuration).
  const Eigen::VectorXd& last_kitchen_positions() const { return last_kitchen_q_; }
  /// Where every episode starts: the task's start posture.
  std::optional<Eigen::VectorXd> ReportedPositions() override { return start_; }
  std::optional<bool> LastSuccess() const override;
  /// Evaluation only: the object joint's position and the gripper's state at each frame of the
  /// last episode (a halted episode's success is judged at its last frame).
  const std::vector<double>& last_object_positions() const { return last_object_q_; }
  const std::vector<bool>& last_gripper_closed() const { return last_gripper_closed_; }
  /// Evaluation only, as LastSuccess.
  const EpisodeOutcome& last_outcome() const { return last_outcome_; }
  /// The camera model of the frames (the task's, scaled).
  const calibration::CameraModel& camera() const { return camera_; }

 private:
  const Task& task_;
  const twin::RobotModel& robot_;
  SimulatedRobotOptions options_;
  SimKitchenView view_;
  calibration::CameraModel camera_;
  Eigen::VectorXd start_;
  bool has_outcome_ = false;
  EpisodeOutcome last_outcome_;
  std::vector<double> last_object_q_;
  Eigen::VectorXd last_kitchen_q_;
  std::vector<bool> last_gripper_closed_;
};

}  // namespace whirl::sim
