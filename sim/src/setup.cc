#include "whirl/sim/setup.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "whirl/calibration/camera_to_base.h"
#include "whirl/calibration/dataset.h"
#include "whirl/common/split_mix.h"
#include "whirl/sim/calibration_views.h"

namespace whirl::sim {

namespace fs = std::filesystem;

Pose CalibrateSimTask(const Task& task, const twin::RobotModel& robot, const fs::path& dir,
                      int poses, std::uint64_t seed, std::string* line) {
  CalibrationViewOptions o;
  o.poses = poses;
  o.seed = seed;
  const CalibrationViews truth = RenderCalibrationViews(task, robot, o);
  WriteCalibrationViews(truth, dir, "`whirl sim calibration` for " + task.file.filename().string());
  // Nobody reads the intrinsics check here: the views have the true intrinsics.
  calibration::SolverOptions solver;
  solver.check_intrinsics = false;
  const calibration::CalibrationResult r =
      calibration::SolveDataset(calibration::LoadCalibrationDataset(dir), solver);
  calibration::SaveCalibrationYaml(r, dir / "calibration.yaml");
  if (line != nullptr) {
    const Pose error = truth.X_BC.inverse() * r.X_BC;
    char buffer[256];
    std::snprintf(buffer, sizeof(buffer),
                  "%-13s %d frames, X_BC off by %.1f mm and %.3f deg (rms %.2f px)",
                  task.name.c_str(), r.frames_used, 1e3 * error.translation().norm(),
                  Eigen::AngleAxisd(error.linear()).angle() * 180.0 / M_PI, r.rms_reprojection_px);
    *line = buffer;
  }
  return r.X_BC;
}

SimSetup::SimSetup(const std::vector<fs::path>& task_files, const fs::path& calibration_dir,
                   const SimSetupOptions& options,
                   const std::function<void(const std::string&)>& print) {
  if (task_files.empty()) throw std::invalid_argument("no tasks");
  // Train instances first, then test ones, each in the order given.
  std::vector<std::unique_ptr<Task>> loaded;
  for (const fs::path& f : task_files) loaded.push_back(std::make_unique<Task>(LoadTaskYaml(f)));
  for (auto split : {TaskSplit::kTrain, TaskSplit::kTest}) {
    for (auto& t : loaded) {
      if (t && t->split == split) tasks_.push_back(std::move(t));
    }
  }
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (tasks_[i]->name == tasks_[j]->name) {
        throw std::invalid_argument("task '" + tasks_[i]->name + "' is given twice");
      }
    }
  }
  for (const auto& t : tasks_) RequireSameRobot(*tasks_.front(), *t, "give the tasks the same `robot`");
  robot_ = std::make_unique<twin::RobotModel>(twin::RobotModel::LoadUrdf(tasks_.front()->robot_urdf));
  session_gap_ = options.gap.enabled;
  for (const auto& t : tasks_) {
    const SessionPair sessions = DrawSessions(*t, options.gap, options.demo_seed);
    human_sessions_.push_back(std::make_unique<Task>(InSession(*t, sessions.human)));
    robot_sessions_.push_back(std::make_unique<Task>(InSession(*t, sessions.robot)));
    const Task& human = *human_sessions_.back();
    const Task& robot = *robot_sessions_.back();
    std::string line;
    const Pose X_BC_robot = CalibrateSimTask(robot, *robot_, calibration_dir / t->name, options.calibration_poses,
                                             options.calibration_seed, &line);
    // Each session calibrated on its own (other tag views); without the gap, one for both.
    Pose X_BC_human = X_BC_robot;
    if (options.gap.enabled) {
      X_BC_human = CalibrateSimTask(human, *robot_, calibration_dir / (t->name + ".demonstration"),
                                    options.calibration_poses, SplitMix(options.calibration_seed + 1), nullptr);
      line += "; the camera nudged " + DescribeNudge(sessions.robot.nudge_C) + " since the demonstration";
    }
    sims_.push_back(
        std::make_unique<SimTask>(human, X_BC_human, robot, X_BC_robot, *robot_, options.demo_seed, options.sim));
    const PriorTrial& p = sims_.back()->prior_trial();
    char more[256];
    std::snprintf(more, sizeof(more),
                  "; %s; prior waypoints %.1f / %.1f / %.1f cm from the hand's truth, it %s",
                  ToString(t->split), 100 * p.error_interaction_m, 100 * p.error_mid_m,
                  100 * p.error_end_m,
                  !p.executed ? ("is screened out: " + p.verdict.reason).c_str()
                  : p.success ? "succeeds"
                  : p.outcome.stopped ? "fails (a guarded stop)"
                                      : "fails");
    if (print) print(line + more);
  }
}

SimSetup::~SimSetup() = default;

std::vector<learner::WhirlTask> SimSetup::WhirlTasks(bool agent_agnostic, const TaskFilter& include) const {
  std::vector<learner::WhirlTask> out;
  for (std::size_t i = 0; i < sims_.size(); ++i) {
    if (include && !include(*tasks_[i])) continue;
    out.push_back(sims_[i]->whirl_task(agent_agnostic));
    out.back().evaluate_only = tasks_[i]->split == TaskSplit::kTest;
  }
  return out;
}

Json SimSetup::PriorSummary() const {
  Json j = Json::object();
  for (const auto& s : sims_) {
    const PriorTrial& p = s->prior_trial();
    j[s->task().name] = {{"type", ToString(s->task().type)},
                         {"split", ToString(s->task().split)},
                         {"success", p.success},
                         {"executed", p.executed},
                         {"screen", p.verdict.reason}};
  }
  return j;
}

int SamplesPerRun(const learner::WhirlConfig& config, const SimSetup& setup, const TaskFilter& include) {
  int n = 0;
  for (const auto& t : setup.tasks()) {
    if (include && !include(*t)) continue;
    n += t->split == TaskSplit::kTest ? config.test_samples : config.samples;
  }
  return n * config.iterations;
}

std::vector<learner::SampleRecord> RunExperiment(const learner::WhirlConfig& config,
                                                 const learner::VideoEncoder& encoder, const SimSetup& setup, const fs::path& dir,
                                                 const std::function<void(int, int)>& progress,
                                                 const TaskFilter& include, const RobotBinding& bind,
                                                 learner::RobotPool* pool) {
  learner::ExperimentStore store = fs::exists(dir / "record.jsonl")
                                       ? learner::ExperimentStore::Resume(dir)
                                       : learner::ExperimentStore::Create(dir);
  learner::Whirl whirl(config, encoder, store);
  const int total = SamplesPerRun(config, setup, include);
  int done = 0;
  std::vector<learner::WhirlTask> tasks = setup.WhirlTasks(config.agent_agnostic, include);
  if (bind) {
    for (learner::WhirlTask& t : tasks) {
      for (const auto& task : setup.tasks()) {
        if (task->name == t.name) bind(*task, &t);
      }
    }
  }
  whirl.Train(tasks, [&](int, const std::string&, int, int) {
    if (progress) progress(++done, total);
  }, pool);
  return store.records();
}

Counts& Counts::operator+=(const Counts& o) {
  executed += o.executed;
  success += o.success;
  for (const auto& [reason, n] : o.screened_out) screened_out[reason] += n;
  return *this;
}

RecordCounts CountRecord(const std::vector<learner::SampleRecord>& records, int iterations) {
  RecordCounts counts;
  for (const learner::SampleRecord& r : records) {
    if (r.iteration < 0 || r.iteration >= iterations || !r.robot_error.empty()) continue;
    std::vector<Counts>& per = counts[r.task];
    per.resize(iterations);
    Counts& c = per[r.iteration];
    if (r.executed) {
      ++c.executed;
      c.success += r.success.value_or(false);
    } else {
      ++c.screened_out[r.verdict];
    }
  }
  return counts;
}

Json Rate(const Counts& c) {
  return c.executed > 0 ? Json(static_cast<double>(c.success) / c.executed) : Json(nullptr);
}

void AddByType(const RecordCounts& counts, const SimSetup& setup, int iterations, TypeCounts* into) {
  for (const auto& t : setup.tasks()) {
    std::vector<Counts>& sum = (*into)[ToString(t->type)][ToString(t->split)];
    sum.resize(iterations);
    const auto it = counts.find(t->name);
    if (it == counts.end()) continue;
    for (int i = 0; i < iterations && i < static_cast<int>(it->second.size()); ++i) sum[i] += it->second[i];
  }
}

Json RatesJson(const TypeCounts& counts) {
  Json j = Json::object();
  for (const auto& [type, splits] : counts) {
    for (const auto& [split, per] : splits) {
      Json rates = Json::array();
      for (const Counts& c : per) rates.push_back(Rate(c));
      j[type][split] = rates;
    }
  }
  return j;
}

const char* const kResultsNote =
    "keys other than 'about' are methods: method -> task type -> split -> success rate per "
    "iteration (iteration 0: Gaussian samples around the prior)";

Json ExperimentResults(const std::string& command, std::uint64_t seed, const SimSetup& setup,
                       const RecordCounts& counts, int iterations, const learner::EncoderConfig& encoder) {
  TypeCounts by_type;
  AddByType(counts, setup, iterations, &by_type);
  Json results;
  results["about"]["command"] = command;
  results["about"]["seeds"] = {seed};
  results["about"]["note"] = kResultsNote;
  results["about"]["encoder"] = learner::EncoderJson(encoder);
  results["about"]["session_gap"] = setup.session_gap();
  results["about"]["prior"] = setup.PriorSummary();
  for (const auto& t : setup.tasks()) {
    Json instance;
    instance["type"] = ToString(t->type);
    instance["split"] = ToString(t->split);
    instance["rates"] = Json::array();
    instance["screened_out"] = Json::array();
    // CountRecord gives a task with any record one Counts per iteration.
    if (const auto it = counts.find(t->name); it != counts.end()) {
      for (const Counts& c : it->second) {
        instance["rates"].push_back(Rate(c));
        instance["screened_out"].push_back(c.screened_out);
      }
    }
    results["about"]["instances"][t->name] = instance;
  }
  results["WHIRL"] = RatesJson(by_type);
  return results;
}

}  // namespace whirl::sim
