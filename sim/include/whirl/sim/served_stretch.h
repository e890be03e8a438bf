#pragma once
/// @file The simulated Stretch behind the link's robot server (`whirl sim serve`,
/// docs/robot-link.md, "The simulated Stretch"): the same SimulatedRobot the in-process runs use
/// (physics, execution error, the task's camera), as a link::RobotBackend. Each episode is
/// simulated whole when it is accepted (in a worker thread, the frames encoded as PNG as a
/// camera would while the robot moves) and then played by the wall clock, `time_scale` times
/// faster than real time, so that the watchdog, `stop` and the runstop cut it where they act: a
/// halted episode keeps the frames up to that moment, and its success is judged on the kitchen
/// at its last frame. Between episodes the simulated lab puts the kitchen and the robot back at
/// the task's start — or, with `manual_resets`, as in a real kitchen, the robot stays where it
/// stopped and the kitchen as the episode left it until a person resets it. A `capture` renders
/// the kitchen and the robot as they are now at the camera's full resolution; a person
/// demonstrating the task (Demonstrate) is what the camera sees until the demonstration ends.

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include "whirl/link/server.h"
#include "whirl/sim/human_demo.h"
#include "whirl/sim/kitchen_view.h"
#include "whirl/sim/simulated_robot.h"
#include "whirl/sim/task.h"
#include "whirl/twin/robot_model.h"

namespace whirl::sim {

struct ServedStretchOptions {
  /// The simulated robot: the same options as the in-process runs' (SimTaskOptions::robot).
  SimulatedRobotOptions robot;
  /// The episode plays this many times faster than real time (> 0; tests use more than 1).
  double time_scale = 1.0;
  /// Whether the robot starts homed (`home` on the server's stdin homes it).
  bool homed = true;
  /// As in a real kitchen: between episodes the robot stays where it stopped and the kitchen as
  /// the episode left it, until ResetKitchen (`reset` on the server's stdin). Off: the simulated
  /// lab resets both before every episode, as the in-process runs do.
  bool manual_resets = false;
  /// The simulated person's demonstration (Demonstrate): its options (seed: the task's demo seed).
  SimHumanOptions demo;
};

class ServedStretch : public link::RobotBackend {
 public:
  /// Keeps references to `task` and `robot`; throws std::invalid_argument for bad options.
  ServedStretch(const Task& task, const twin::RobotModel& robot, const ServedStretchOptions& options = {});
  ~ServedStretch() override;

  /// A person at the robot (any thread): the runstop button and homing.
  void PressRunstop() { runstopped_ = true; }
  void ReleaseRunstop() { runstopped_ = false; }
  void Home() { homed_ = true; }
  /// A person puts the kitchen back at the task's start (manual_resets; applied between episodes).
  void ResetKitchen() { reset_requested_ = true; }
  /// A person starts demonstrating the task in front of the camera: from the next loop turn,
  /// captures show the demonstration's frame at that moment (the robot parked out of the
  /// picture), until it ends or the robot moves. Ignored while the robot moves.
  void Demonstrate() { demo_requested_ = true; }

  link::RobotDescription Describe() const override;
  nlohmann::json HelloExtra() const override;
  std::vector<double> Joints() override;
  bool Homed() override { return homed_; }
  bool Runstopped() override { return runstopped_; }
  std::optional<link::Refusal> Accept(const link::JointTrajectory& trajectory,
                                      const nlohmann::json& request) override;
  void Begin(const link::JointTrajectory& trajectory, const nlohmann::json& request,
             std::int64_t execute_seq) override;
  void Advance(double now_s) override;
  bool Moving() override { return moving_; }
  void Halt(const std::string& reason) override;
  const link::EpisodeRecord* LastEpisode() override { return episode_.execute_seq >= 0 ? &episode_ : nullptr; }
  link::CaptureRecord Capture() override;

 private:
  struct Simulated;  // an episode simulated by the worker
  void Record(double played_s);
  void Finish(double played_s, const std::string* halt_reason);
  double Played(double now_s) const;

  const Task& task_;
  const twin::RobotModel& robot_;
  ServedStretchOptions options_;
  SimulatedRobot sim_;
  link::RobotDescription description_;
  Eigen::VectorXd q_start_;
  std::atomic<bool> homed_, runstopped_{false}, reset_requested_{false}, demo_requested_{false};
  Eigen::VectorXd q_now_;        // the robot between episodes
  Eigen::VectorXd kitchen_now_;  // the kitchen between episodes (manual_resets)
  int captures_ = 0;
  std::unique_ptr<SimulatedHumanDemo> demo_;
  double demo_start_s_ = -1;     // robot clock; -1: no demonstration under way
  link::CaptureRecord DemoCapture();
  Eigen::VectorXd PositionsNow(bool* gripper_closed) const;  // gripper_closed may be null
  bool moving_ = false;
  double now_s_ = 0;
  double ready_s_ = -1;  // when the worker's episode began to play (robot clock); -1: not yet
  std::thread worker_;
  std::shared_ptr<Simulated> simulated_, accepted_;
  link::EpisodeRecord episode_;
  std::unique_ptr<SimKitchenView> capture_view_;  // the full-resolution camera
};

}  // namespace whirl::sim
