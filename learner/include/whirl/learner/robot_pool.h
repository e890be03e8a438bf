#pragma once
/// @file Several robots for one experiment (docs/learner.md, "Several robots"): each robot serves
/// some of the tasks (its kitchen's), and the samples of an iteration are dealt to the robots as
/// they become free, one worker thread per robot, so that all robots execute at once. The pool
/// knows nothing of WHIRL: it deals jobs (task, sample) and calls back.
///
/// A robot lost while it runs a job (twin::RobotUnavailable: the link is down, its runstop is
/// pressed) gives the job back to the front of its task's queue, to be dealt again to the next
/// robot of that task that is free — another robot of the same kitchen, or the lost one when it
/// answers again. The lost robot is probed (Robot::ReportedPositions, which reconnects a robot
/// over the link) until it answers; meanwhile only its tasks wait, the other robots go on. When
/// no robot of a task with samples to run has answered for `wait_s`, the pool stops the run:
/// the robots finish the jobs they are running, and Deal throws twin::RobotUnavailable.

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "whirl/twin/robot.h"

namespace whirl::learner {

struct PooledRobot {
  /// For messages: its endpoint, e.g. "tcp://stretch-1:4710".
  std::string name;
  twin::Robot* robot = nullptr;
  /// Evaluation only (may be null).
  const twin::SuccessJudge* judge = nullptr;
  /// The tasks it serves, by WhirlTask::name.
  std::vector<std::string> tasks;
};

struct RobotPoolOptions {
  /// How long the samples of a task wait for one of its robots to answer before the run stops.
  double wait_s = 600.0;
  /// Between two probes of a lost robot (each probe may itself take the link's reconnect time).
  double probe_period_s = 1.0;
  /// A line for a person (may be empty): a robot lost, back, or given up.
  std::function<void(const std::string&)> log;
  bool IsValid(std::string* why) const;
};

class RobotPool {
 public:
  /// Throws std::invalid_argument for no robots, a null robot, a robot with no tasks or invalid
  /// options. Keeps the robots' pointers.
  explicit RobotPool(std::vector<PooledRobot> robots, const RobotPoolOptions& options = {});
  ~RobotPool();

  /// Runs jobs (t, 0 .. jobs[t]-1) for each task t of `tasks` (names), each on one robot that
  /// serves task t, in order within a task, until every job has run: run(t, job, robot) is
  /// called on the robot's worker thread and must be safe to call from several threads at once
  /// (for different robots). Throws std::invalid_argument when a task with jobs has no robot;
  /// twin::RobotUnavailable when a task's robots stayed lost for wait_s, or the first other
  /// exception a job threw (twin::StartPostureRejected included: no robot of that posture can
  /// run anything), after the jobs under way have finished.
  void Deal(const std::vector<std::string>& tasks, const std::vector<int>& jobs,
            const std::function<void(int task, int job, const PooledRobot& robot)>& run);

  const std::vector<PooledRobot>& robots() const { return robots_; }
  /// Whether robot `r` is lost (from a job's loss until a probe answers; kept between Deals).
  bool lost(int r) const;

 private:
  struct DealState;
  enum class ProbeResult { kBack, kNoWork, kGaveUp };
  void Worker(DealState& deal, int r);
  ProbeResult Probe(DealState& deal, int r);

  std::vector<PooledRobot> robots_;
  RobotPoolOptions options_;
  std::vector<char> lost_;  // per robot; guarded by the Deal's mutex while one runs
};

}  // namespace whirl::learner
