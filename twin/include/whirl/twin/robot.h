#pragma once
/// @file The robot the learner acts through (docs/learner.md, "Robots"), and the gate in front of
/// it: one interface for the real Stretch and the simulated one (sim/simulated_robot.h). A Robot executes only a
/// ScreenedTrajectory, which only a SafetyFilter makes, and only from a trajectory the twin's
/// screen passed: an unscreened or rejected sample cannot reach a robot through this interface.
/// What comes back is what a real robot gives the learner: the external camera's frames and
/// depth, the robot's own joint readings and whether it made a guarded stop. The simulator's
/// truth (success) is behind a separate SuccessJudge, for evaluation only.

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "whirl/twin/screen.h"
#include "whirl/twin/trajectory.h"

namespace whirl::twin {

class SafetyFilter;

/// A trajectory with the screen's passing verdict. Copyable; made only by SafetyFilter::Check.
class ScreenedTrajectory {
 public:
  const twin::Trajectory& trajectory() const { return trajectory_; }
  const twin::Verdict& verdict() const { return verdict_; }

 private:
  friend class SafetyFilter;
  ScreenedTrajectory(twin::Trajectory trajectory, twin::Verdict verdict)
      : trajectory_(std::move(trajectory)), verdict_(std::move(verdict)) {}
  twin::Trajectory trajectory_;
  twin::Verdict verdict_;
};

/// The gate between the learner and a robot: the twin's screen (docs/twin.md, "Screen").
class SafetyFilter {
 public:
  /// Keeps a reference to `screen`.
  explicit SafetyFilter(const twin::Screen& screen) : screen_(screen) {}
  /// The screen's verdict on `trajectory`; a ScreenedTrajectory only when it passed (and the
  /// trajectory is complete: no IK failure, at least one step).
  std::optional<ScreenedTrajectory> Check(twin::Trajectory trajectory,
                                          twin::Verdict* verdict = nullptr) const;
  /// The screen's verdict on the start posture alone (joint limits, self- and scene collision at
  /// `q_start`): a start that fails would reject every sample at step 0, so callers refuse it
  /// once, saying the start posture is the problem (StartPostureMessage).
  twin::Verdict CheckStart(const Eigen::VectorXd& q_start) const;

 private:
  const twin::Screen& screen_;
};

/// What executing a trajectory gave: frames at the robot's frame period from the start to the
/// end of the episode.
struct RobotVideo {
  std::vector<cv::Mat> colour;           // CV_8UC3 BGR, the external camera
  std::vector<cv::Mat> depth;            // CV_16UC1 mm, aligned to colour (may be empty)
  std::vector<Eigen::VectorXd> q_robot;  // the robot's joint readings at each frame
  std::vector<double> t_s;
  bool stopped = false;                  // a guarded stop, and what the robot said
  std::string stop_reason;
};

/// Thrown by Robot::Execute when the robot cannot execute now for a reason outside the sample:
/// the link to it is lost, its runstop is pressed, it is not homed. The sample is not executed;
/// the learner records it so and stops, to be resumed when the robot is back.
class RobotUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Thrown by Robot::ReportedPositions (before the sample is screened) or Robot::Execute when a
/// person at the robot decided not to run this sample (a live session's operator, `s`): the
/// sample is recorded as not executed, with the reason (its verdict "skipped" when it was never
/// screened), and the learner draws its replacement as it does for a sample the screen rejected.
class SampleSkipped : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The robot's start posture fails the screen: every sample would be rejected at step 0.
class StartPostureRejected : public RobotUnavailable {
 public:
  using RobotUnavailable::RobotUnavailable;
};

/// "the start posture fails the screen: <reason> at <link> (<detail>)": what a person is told
/// once, instead of every sample's rejection at step 0.
std::string StartPostureMessage(const twin::Verdict& verdict);

class Robot {
 public:
  virtual ~Robot() = default;
  virtual std::string name() const = 0;
  /// Executes the trajectory from the start posture and returns to it (the trajectory ends
  /// there: docs/notation.md). `episode_seed` seeds whatever the robot simulates (rendering noise), so that a
  /// resumed experiment repeats an episode exactly; a real robot ignores it. A robot that refuses
  /// the trajectory returns no frames, stopped, with its reason; throws RobotUnavailable.
  virtual RobotVideo Execute(const ScreenedTrajectory& trajectory, std::uint64_t episode_seed) = 0;
  /// The robot's joints now, as it reports them (the model's positions): the start posture the
  /// twin screens the next episode from. nullopt: the robot does not report, and the task's start
  /// posture is used. May throw RobotUnavailable.
  virtual std::optional<Eigen::VectorXd> ReportedPositions() { return std::nullopt; }
};

/// Evaluation only: whether the last episode met the task's success criterion, when the robot
/// can know (the simulator; on a real robot a person or nothing). The learner never reads it.
class SuccessJudge {
 public:
  virtual ~SuccessJudge() = default;
  virtual std::optional<bool> LastSuccess() const = 0;
};

}  // namespace whirl::twin
