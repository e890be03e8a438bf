#pragma once
/// @file The robot of a live training session (docs/live-training.md, "Live training"): the
/// link's robot behind the learner's twin::Robot, one view per task, with what a real kitchen
/// needs between episodes.
///   - Before a sample is screened (ReportedPositions): the robot back at the task's start
///     posture (a joint move screened against a scene taken then), the kitchen reset after the
///     last episode — a scripted reset, screened like any sample, or the operator asked (and at
///     a session's first sample, whether the kitchen is at its start): reset it, then Enter goes on, `s` skips the sample (twin::SampleSkipped), `q` ends the session
///     (SessionEnded) — and every `gate_every` episodes, and before the first, a gate: the robot
///     homed and not runstopped, a fresh scene (the screen's scene replaced in place, so this
///     sample is screened against the reset kitchen), and the calibration re-checked live. A gate
///     that fails pauses the session (GateFailed, saying what to do).
///   - Interrupt (Ctrl-C) stops the robot at once; the episode in flight is recorded as not
///     executed (link::Interrupted).

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "whirl/calibration/calibration_check.h"
#include "whirl/calibration/camera_to_base.h"
#include "whirl/live/calibration_capture.h"
#include "whirl/live/live_scene.h"
#include "whirl/twin/action.h"
#include "whirl/twin/robot.h"
#include "whirl/twin/scene.h"

namespace whirl::live {

/// The operator ended the session (`q`): the sample is recorded as not executed; --resume goes on.
class SessionEnded : public twin::RobotUnavailable {
 public:
  using twin::RobotUnavailable::RobotUnavailable;
};

/// A gate failed (the camera moved, the robot is not homed, a reset fails the screen).
class GateFailed : public twin::RobotUnavailable {
 public:
  using twin::RobotUnavailable::RobotUnavailable;
};

enum class OperatorAnswer { kGo, kSkip, kQuit };
/// Asks the person at the robot; the text says what to reset and what the keys do.
using OperatorPrompt = std::function<OperatorAnswer(const std::string& prompt)>;

struct SessionOptions {
  /// Episodes between gates (a gate also comes before the first episode).
  int gate_every = 10;
  LiveCheckOptions check;
  LiveSceneOptions scene;
  MoveOptions move;
  /// Each gate's scene (gate-NNN.pcd) and colour frame (gate-NNN.png) are written here.
  std::filesystem::path gate_dir;
  /// How far the robot may be from a task's start before it is moved there (m or rad).
  double start_tolerance = 0.01;
  bool IsValid(std::string* why) const;
};

/// How a task's kitchen is put back between episodes.
struct TaskReset {
  /// What the operator resets ("close the drawer"); shown in the prompt.
  std::string note;
  /// A scripted reset: this Ψ from the start posture, screened and executed after each episode,
  /// instead of asking the operator; read from `psi_file` (kept so that --resume reads it again).
  std::optional<twin::Psi> psi;
  std::filesystem::path psi_file;
};

/// What the session shares across its tasks: the link's robot, the twin (its scene is replaced
/// at each gate), the calibration and the operator.
class LiveSession {
 public:
  /// Keeps references to everything given; `scene` is the one `filter`'s screen reads.
  LiveSession(link::LinkRobot& robot, const twin::RobotModel& model, const twin::StretchIk& ik, twin::Scene& scene,
              const twin::SafetyFilter& filter, const calibration::StoredCalibration& calibration,
              std::string calibration_file, const SessionOptions& options, OperatorPrompt ask,
              std::function<void(const std::string&)> log, twin::TrajectoryOptions trajectory);
  ~LiveSession();

  /// One task's view: a twin::Robot (and SuccessJudge, the robot's label when it has one).
  twin::Robot* AddTask(const std::string& name, const Eigen::VectorXd& q_start, const TaskReset& reset);
  /// Stops the robot at once (signal-safe): see link::LinkRobot::Interrupt.
  void Interrupt() { robot_.Interrupt(); }
  int gates() const { return gates_; }

 private:
  class TaskRobot;
  friend class TaskRobot;
  Eigen::VectorXd BeforeSample(const TaskRobot& task);
  twin::RobotVideo RunEpisode(const TaskRobot& task, const twin::ScreenedTrajectory& trajectory,
                              std::uint64_t episode_seed);
  void ScriptedReset(const TaskRobot& task);
  void AskOperator(const TaskRobot& task);
  void RefreshScene(const std::string& name = "");
  void GateScene();
  void GateCalibration();
  void RequireReady();
  void Log(const std::string& line) const;

  link::LinkRobot& robot_;
  const twin::RobotModel& model_;
  const twin::StretchIk& ik_;
  twin::Scene& scene_;
  const twin::SafetyFilter& filter_;
  const calibration::StoredCalibration& calibration_;
  std::string calibration_file_;
  SessionOptions options_;
  OperatorPrompt ask_;
  std::function<void(const std::string&)> log_;
  twin::TrajectoryOptions trajectory_;
  std::vector<std::unique_ptr<TaskRobot>> tasks_;
  int episodes_since_gate_ = 0;
  int gates_ = 0;
  /// The task whose episode ran last and whose kitchen has not been reset since (nullptr: none).
  const TaskRobot* unreset_ = nullptr;
  bool asked_ = false;  // the operator has been asked once this session
};

}  // namespace whirl::live
