#include "whirl/live/session_robot.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "whirl/common/file_io.h"
#include "whirl/twin/trajectory.h"

namespace whirl::live {

bool SessionOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& s) {
    if (why != nullptr) *why = s;
    return false;
  };
  if (gate_every < 1) return fail("gate_every must be >= 1");
  if (check.poses < 3) return fail("check.poses must be >= 3 (the check needs 3 frames with the tag)");
  if (!(start_tolerance > 0)) return fail("start_tolerance must be > 0");
  return true;
}

// One task's view of the session: the learner's twin::Robot for that task.
class LiveSession::TaskRobot : public twin::Robot, public twin::SuccessJudge {
 public:
  TaskRobot(LiveSession& session, std::string name, Eigen::VectorXd q_start, TaskReset reset)
      : session_(session), name_(std::move(name)), q_start_(std::move(q_start)), reset_(std::move(reset)) {}
  std::string name() const override { return "live:" + name_; }
  std::optional<Eigen::VectorXd> ReportedPositions() override { return session_.BeforeSample(*this); }
  twin::RobotVideo Execute(const twin::ScreenedTrajectory& t, std::uint64_t seed) override {
    return session_.RunEpisode(*this, t, seed);
  }
  std::optional<bool> LastSuccess() const override { return session_.robot_.LastSuccess(); }

  const std::string& task() const { return name_; }
  const Eigen::VectorXd& q_start() const { return q_start_; }
  const TaskReset& reset() const { return reset_; }

 private:
  LiveSession& session_;
  std::string name_;
  Eigen::VectorXd q_start_;
  TaskReset reset_;
};

LiveSession::LiveSession(link::LinkRobot& robot, const twin::RobotModel& model, const twin::StretchIk& ik,
                         twin::Scene& scene, const twin::SafetyFilter& filter,
                         const calibration::StoredCalibration& calibration, std::string calibration_file,
                         const SessionOptions& options, OperatorPrompt ask, std::function<void(const std::string&)> log,
                         twin::TrajectoryOptions trajectory)
    : robot_(robot),
      model_(model),
      ik_(ik),
      scene_(scene),
      filter_(filter),
      calibration_(calibration),
      calibration_file_(std::move(calibration_file)),
      options_(options),
      ask_(std::move(ask)),
      log_(std::move(log)),
      trajectory_(std::move(trajectory)),
      episodes_since_gate_(options.gate_every) {  // a gate before the first episode
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("live session: " + why);
  options_.move.trajectory = trajectory_;
  options_.check.move = options_.move;
}

LiveSession::~LiveSession() = default;

twin::Robot* LiveSession::AddTask(const std::string& name, const Eigen::VectorXd& q_start, const TaskReset& reset) {
  tasks_.push_back(std::make_unique<TaskRobot>(*this, name, q_start, reset));
  return tasks_.back().get();
}

void LiveSession::Log(const std::string& line) const {
  if (log_) log_(line);
}

// Before a sample of `task` is screened: the robot back at the task's start (screened against a
// scene taken now: the last episode may have left the kitchen changed), the kitchen reset (the
// scripted reset, or the operator asked), then a gate when one is due — after the reset, so that
// its scene is of the kitchen the sample will meet. Returns where the robot is.
Eigen::VectorXd LiveSession::BeforeSample(const TaskRobot& task) {
  if ((PostureNow(robot_) - task.q_start()).cwiseAbs().maxCoeff() > options_.start_tolerance) {
    Log("the robot back to " + task.task() + "'s start posture");
    RefreshScene();
    MoveOptions back = options_.move;
    back.leave_contact = true;  // it may have stopped touching the handle: leave it first
    try {
      MoveTo(robot_, model_, ik_, filter_, task.q_start(), back, "the move to " + task.task() + "'s start");
    } catch (const MoveRefused& e) {
      throw GateFailed(std::string(e.what()) + ": move the robot to the start by hand (or clear the way), then "
                       "whirl train --resume");
    }
  }
  if (unreset_ != nullptr && unreset_->reset().psi) {
    ScriptedReset(*unreset_);
  } else if (unreset_ != nullptr || !asked_) {  // a session's first sample: is the kitchen at its start?
    AskOperator(task);
  }
  if (episodes_since_gate_ >= options_.gate_every) {
    GateScene();
    GateCalibration();  // at the start posture, where the tag was seen when the session began
  }
  return PostureNow(robot_);
}

// The operator resets the kitchen (or checks it is at the task's start), then chooses.
void LiveSession::AskOperator(const TaskRobot& task) {
  std::string prompt = "task " + task.task() + ", next sample: ";
  if (unreset_ != nullptr) {
    prompt += "reset the kitchen after " + unreset_->task() + "'s episode" +
              (unreset_->reset().note.empty() ? "" : " (" + unreset_->reset().note + ")") + ". ";
  } else {
    prompt += "check that the kitchen is at the task's start" +
              (task.reset().note.empty() ? "" : " (" + task.reset().note + ")") + ". ";
  }
  prompt += "Enter: go on (the sample is screened, then executed); s: skip it; q: end the session";
  asked_ = true;
  switch (ask_(prompt)) {
    case OperatorAnswer::kGo: unreset_ = nullptr; return;
    case OperatorAnswer::kSkip: throw twin::SampleSkipped("skipped by the operator");
    case OperatorAnswer::kQuit: throw SessionEnded("the operator ended the session (q); continue with whirl train --resume");
  }
}

twin::RobotVideo LiveSession::RunEpisode(const TaskRobot& task, const twin::ScreenedTrajectory& trajectory,
                                         std::uint64_t episode_seed) {
  twin::RobotVideo video = robot_.Execute(trajectory, episode_seed);
  ++episodes_since_gate_;
  unreset_ = &task;
  return video;
}

// The task's scripted reset: its Ψ from the start posture, screened against the latest scene.
void LiveSession::ScriptedReset(const TaskRobot& task) {
  Log("scripted reset of " + task.task());
  const Eigen::VectorXd q = PostureNow(robot_);
  twin::Verdict verdict;
  const auto screened = filter_.Check(twin::MakeTrajectory(model_, ik_, q, *task.reset().psi, trajectory_), &verdict);
  if (!screened) {
    throw GateFailed("the scripted reset of " + task.task() + " fails the screen: " + DescribeVerdict(verdict) +
                     "; reset the kitchen by hand (or fix the reset's Ψ), then whirl train --resume");
  }
  const twin::RobotVideo v = robot_.Execute(*screened, 0);
  if (v.stopped) {
    throw GateFailed("the scripted reset of " + task.task() + " stopped: " + v.stop_reason +
                     "; reset the kitchen by hand, then whirl train --resume");
  }
  unreset_ = nullptr;
}

// The screen's scene replaced in place by one captured now; kept as NAME.pcd and NAME.png.
void LiveSession::RefreshScene(const std::string& name) {
  LiveScene s = CaptureScene(robot_, model_, calibration_, calibration_file_, options_.scene);
  scene_ = std::move(s.scene);
  if (!options_.gate_dir.empty() && !name.empty()) {
    calibration::SavePointCloud(twin::SceneFileCloud(scene_), options_.gate_dir / (name + ".pcd"));
    WriteBinaryFileAtomically(options_.gate_dir / (name + ".png"), s.frame.colour_png);
  }
}

// Homed and not runstopped, from the state stream.
void LiveSession::RequireReady() {
  const auto s = robot_.client().WaitForState([](const link::RobotState&) { return true; }, 5.0);
  if (!s) throw link::LinkLost("no state from the robot in 5 s");
  if (!s->homed) throw GateFailed("the robot is not homed: home it on the robot, then whirl train --resume");
  if (s->runstopped) throw GateFailed("the runstop is pressed: release it on the robot, then whirl train --resume");
}

// The gate's first half: the robot ready, a fresh scene (the screen's, replaced in place).
void LiveSession::GateScene() {
  ++gates_;
  Log("gate " + std::to_string(gates_) + ": the robot, a fresh scene, the calibration");
  RequireReady();
  char name[32];
  std::snprintf(name, sizeof(name), "gate-%03d", gates_);
  RefreshScene(name);
  Log("gate " + std::to_string(gates_) + ": scene of " + std::to_string(scene_.stats().obstacle_voxels) +
      " obstacle voxels");
}

// The gate's second half: the calibration re-checked live.
void LiveSession::GateCalibration() {
  calibration::CalibrationCheck check;
  try {
    check = CheckCalibrationLive(robot_, model_, ik_, filter_, calibration_, calibration_file_, options_.check, log_);
  } catch (const std::invalid_argument& e) {  // the tag not in view, fewer than 3 frames, another camera
    throw GateFailed("gate " + std::to_string(gates_) + ": the calibration check could not run: " + e.what() +
                     "; then whirl train --resume");
  }
  const std::string text = calibration::DescribeCheck(check, calibration_, options_.check.limits, calibration_file_);
  if (check.verdict != calibration::CheckVerdict::kHolds) {
    throw GateFailed("gate " + std::to_string(gates_) + ": the calibration check did not pass: " + text +
                     "training paused: calibrate again (whirl calibrate capture --connect, whirl calibrate solve --out " +
                     calibration_file_ + "), then whirl train --resume");
  }
  Log("gate " + std::to_string(gates_) + ": calibration holds: " + text.substr(0, text.find('\n')));
  episodes_since_gate_ = 0;
}

}  // namespace whirl::live
