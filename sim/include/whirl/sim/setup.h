#pragma once
// What `whirl demo`, `whirl train` and `whirl study` share (docs/learner.md, "Commands"): the
// simulated kitchen set up as a lab would set up a real one — each task's camera calibrated from
// rendered tag views, the prior extracted from a simulated demonstration, the twin's scene lifted
// through the *estimated* calibration — and a WHIRL experiment run (or resumed) in a folder, with
// its record counted into success rates.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "whirl/common/pose.h"
#include "whirl/learner/experiment_store.h"
#include "whirl/learner/whirl.h"
#include "whirl/sim/session_gap.h"
#include "whirl/sim/sim_task.h"
#include "whirl/sim/task.h"
#include "whirl/twin/robot_model.h"

namespace whirl::sim {

using Json = nlohmann::ordered_json;

/// Calibrates the task's camera from `poses` rendered tag views written to `dir` (the calibrate
/// command's solve); returns the estimated X_BC and, when `line` is set, a line of how far it is
/// from the truth.
Pose CalibrateSimTask(const Task& task, const twin::RobotModel& robot,
                      const std::filesystem::path& dir, int poses, std::uint64_t seed,
                      std::string* line = nullptr);

/// Which of a setup's tasks an experiment uses (empty: all).
using TaskFilter = std::function<bool(const Task&)>;

struct SimSetupOptions {
  /// Tag views per calibration, and the seed of the views.
  int calibration_poses = 20;
  std::uint64_t calibration_seed = 0;
  /// Seed of the simulated demonstrations (one per task), and of the sessions' looks.
  std::uint64_t demo_seed = 1;
  /// The gap between the human's session and the robot's (sim/session_gap.h); with it, each
  /// session is calibrated on its own.
  SessionGapOptions gap;
  SimTaskOptions sim;
};

/// Tasks (train and test instances), each calibrated and with its prior, ready for the loop.
class SimSetup {
 public:
  /// Loads the task files, draws each one's sessions, calibrates the robot's session into
  /// `calibration_dir`/<task> (and with the gap the human's into <task>.demonstration),
  /// extracts the priors.
  /// `print` (may be empty) receives a line per task. Throws std::invalid_argument naming the
  /// file for a bad task, and the task when its prior cannot be extracted.
  SimSetup(const std::vector<std::filesystem::path>& task_files,
           const std::filesystem::path& calibration_dir, const SimSetupOptions& options,
           const std::function<void(const std::string&)>& print = {});
  ~SimSetup();

  /// Train instances first, then test ones (evaluate_only), each in the order given; human
  /// videos agent-agnostic or raw (SimTask::whirl_task).
  std::vector<learner::WhirlTask> WhirlTasks(bool agent_agnostic, const TaskFilter& include = {}) const;
  const std::vector<std::unique_ptr<Task>>& tasks() const { return tasks_; }
  const std::vector<std::unique_ptr<SimTask>>& sims() const { return sims_; }
  const twin::RobotModel& robot() const { return *robot_; }
  bool session_gap() const { return session_gap_; }
  /// {task: {success, executed, screen}} of each prior executed once.
  Json PriorSummary() const;

 private:
  std::vector<std::unique_ptr<Task>> tasks_;
  // Per task: the task in the human's session and in the robot's.
  std::vector<std::unique_ptr<Task>> human_sessions_, robot_sessions_;
  std::unique_ptr<twin::RobotModel> robot_;
  bool session_gap_ = false;
  std::vector<std::unique_ptr<SimTask>> sims_;
};

/// Gives a task another robot than the simulated one in this process (`whirl train` with a
/// robot over the link): sets the WhirlTask's robot_io, judge and camera.
using RobotBinding = std::function<void(const Task&, learner::WhirlTask*)>;

/// Runs WHIRL with `config` and `encoder` (config.encoder's, loaded by the caller before any
/// work) on `setup` in the store at `dir`: a new one, or — when `dir` already
/// holds a record — the interrupted run resumed (the record must be what `config` draws).
/// `progress` gets the samples done of `total` (counting the record's). Returns the record.
/// With `pool` (learner/robot_pool.h) the samples are dealt to its robots (several at once; the
/// tasks' robot_io are not used). Throws twin::RobotUnavailable when a robot is lost — with a
/// pool, when a task's robots stayed lost for its wait — (the sample is recorded as not executed).
std::vector<learner::SampleRecord> RunExperiment(
    const learner::WhirlConfig& config, const learner::VideoEncoder& encoder, const SimSetup& setup, const std::filesystem::path& dir,
    const std::function<void(int done, int total)>& progress = {}, const TaskFilter& include = {},
    const RobotBinding& bind = {}, learner::RobotPool* pool = nullptr);

/// Samples an experiment with `config` draws on `setup`'s tasks (train and test), all iterations.
int SamplesPerRun(const learner::WhirlConfig& config, const SimSetup& setup, const TaskFilter& include = {});

/// Per task and iteration: executed samples, successes among them, and the draws the screen
/// rejected by reason.
struct Counts {
  int executed = 0;
  int success = 0;
  std::map<std::string, int> screened_out;
  Counts& operator+=(const Counts& o);
};
/// counts[task][iteration].
using RecordCounts = std::map<std::string, std::vector<Counts>>;
RecordCounts CountRecord(const std::vector<learner::SampleRecord>& records, int iterations);

/// success / executed, or null when nothing executed.
Json Rate(const Counts& c);

/// Counts summed per task type ("drawer", ...) and split ("train", "test"): [type][split][it].
using TypeCounts = std::map<std::string, std::map<std::string, std::vector<Counts>>>;
/// Adds a record's counts to `into` by the types and splits of `setup`'s tasks.
void AddByType(const RecordCounts& counts, const SimSetup& setup, int iterations, TypeCounts* into);
/// type → split → [success rate per iteration] (null where nothing executed).
Json RatesJson(const TypeCounts& counts);

/// results.json's `about.note`: how the file is read (all of demo, train and study).
extern const char* const kResultsNote;

/// results.json of one WHIRL experiment (demo, train): about {command, seeds [seed], note,
/// encoder, prior, instances: task -> {type, split, rates, screened_out} per iteration}, and
/// "WHIRL": type -> split -> rates per iteration of `counts`.
Json ExperimentResults(const std::string& command, std::uint64_t seed, const SimSetup& setup,
                       const RecordCounts& counts, int iterations, const learner::EncoderConfig& encoder);

}  // namespace whirl::sim
