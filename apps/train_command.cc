// `whirl train --config exp.yaml --out DIR` and `whirl train --resume DIR`: WHIRL on a user's own
// tasks (docs/learner.md, "whirl train"). exp.yaml names the task files, WHIRL's parameters and
// the seeds (assets/config/experiment.yaml is an example). The experiment folder keeps a resolved
// copy of both, so that `--resume DIR` continues the run with exactly what it started with.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "live_train.h"
#include "plot.h"
#include "progress.h"
#include "train_experiment.h"
#include "train_robots.h"
#include "whirl/common/file_io.h"
#include "whirl/learner/whirl.h"
#include "whirl/link/client.h"
#include "whirl/sim/setup.h"
#include "whirl/sim/task.h"

namespace whirl::apps {
namespace {

namespace fs = std::filesystem;

struct TrainOptions {
  std::string config;
  std::string out;
  std::string resume;
};

// The experiment folder and its exp.yaml: --out DIR with --config FILE (DIR holding no experiment
// yet), or --resume DIR (its own exp.yaml).
std::pair<fs::path, fs::path> TrainFolderAndFile(const TrainOptions& o) {
  if (!o.resume.empty()) {
    if (!o.config.empty() || !o.out.empty()) {
      throw std::invalid_argument("--resume DIR takes neither --config nor --out: DIR holds both");
    }
    const fs::path dir = o.resume;
    if (!fs::exists(dir / "exp.yaml")) {
      throw std::invalid_argument(dir.string() + ": no exp.yaml: not a folder `whirl train` started");
    }
    return {dir, dir / "exp.yaml"};
  }
  if (o.config.empty() || o.out.empty()) {
    throw std::invalid_argument("whirl train needs --config exp.yaml and --out DIR, or --resume DIR");
  }
  const fs::path dir = o.out;
  if (fs::exists(dir / "experiment" / "record.jsonl") || fs::exists(dir / "exp.yaml")) {
    throw std::invalid_argument(dir.string() + ": holds an experiment already; continue it with --resume " +
                                dir.string() + ", or choose another --out");
  }
  return {dir, o.config};
}

// The simulated kitchen's set-up of the experiment's tasks, calibrated into dir/calibration.
std::unique_ptr<sim::SimSetup> MakeSetup(const Experiment& e, const fs::path& dir) {
  sim::SimSetupOptions so;
  so.calibration_poses = e.calibration_poses;
  so.calibration_seed = e.calibration_seed;
  so.demo_seed = e.demo_seed;
  so.gap.enabled = e.session_gap;
  // A robot over the link films its own kitchen: the robot's session is the task as loaded.
  so.gap.robot_session = e.robot.kind != "stretch" && e.robots.empty();
  return std::make_unique<sim::SimSetup>(e.tasks, dir / "calibration", so, [](const std::string& line) {
    std::printf("  %s\n", line.c_str());
    std::fflush(stdout);
  });
}

// results.json, learning_curve.png and the table of successes per task and iteration.
void WriteTrainResults(const std::string& command, const Experiment& e, const learner::WhirlConfig& config,
                       const sim::SimSetup& setup, const std::vector<learner::SampleRecord>& records,
                       const fs::path& dir) {
  const sim::RecordCounts counts = sim::CountRecord(records, config.iterations);
  Json results = sim::ExperimentResults(command, e.seed, setup, counts, config.iterations, config.encoder);
  WriteTextFileAtomically(dir / "results.json", results.dump(2) + "\n");
  DrawLearningCurves(results, {"WHIRL"}, "whirl train: success per iteration", config.iterations,
                     dir / "learning_curve.png");
  std::printf("\n%-16s", "task");
  for (int it = 0; it < config.iterations; ++it) std::printf("  iteration %d", it);
  std::printf("\n");
  for (const auto& t : setup.tasks()) {
    std::printf("%-16s", (t->name + (t->split == sim::TaskSplit::kTest ? " (test)" : "")).c_str());
    for (const sim::Counts& c : counts.at(t->name)) std::printf("  %5d/%-5d", c.success, c.executed);
    std::printf("\n");
  }
}

int RunTrain(const TrainOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const auto [dir, file] = TrainFolderAndFile(o);
  // A real kitchen's experiment (a `kitchen:` section): its inputs are files, its robot the link's.
  if (IsLiveExperimentYaml(file)) return RunLiveTrain(file, dir, !o.resume.empty());
  const Experiment e = LoadExperimentYaml(file);
  // The parameters before any work, so that a bad file stops it at once.
  learner::WhirlConfig config =
      e.whirl_config.empty() ? learner::WhirlConfig{} : learner::LoadWhirlConfigYaml(e.whirl_config);
  config.seed = e.seed;
  const std::unique_ptr<learner::VideoEncoder> encoder = learner::MakeEncoder(config.encoder);
  for (const fs::path& t : e.tasks) sim::LoadTaskYaml(t);
  if (o.resume.empty()) {
    fs::create_directories(dir);
    SaveExperimentYaml(e, dir / "exp.yaml");
  }
  std::printf("%s %s: %zu tasks; %d iterations of %d samples (%d per test task); encoder %s\n",
              o.resume.empty() ? "whirl train" : "whirl train --resume", dir.string().c_str(),
              e.tasks.size(), config.iterations, config.samples, config.test_samples,
              learner::Describe(config.encoder).c_str());
  std::fflush(stdout);
  const std::unique_ptr<sim::SimSetup> setup = MakeSetup(e, dir);
  const TrainRobots robots(e, *setup);
  Progress progress("samples", sim::SamplesPerRun(config, *setup));
  std::vector<learner::SampleRecord> records;
  try {
    records = sim::RunExperiment(config, *encoder, *setup, dir / "experiment",
                                 [&](int done, int) { progress.Update(done); }, {}, robots.Binding(), robots.pool());
  } catch (const twin::RobotUnavailable& lost) {
    throw std::runtime_error(std::string("the robot is unavailable: ") + lost.what() +
                             "; the sample in flight is recorded as not executed; when the robot is back, "
                             "continue with whirl train --resume " + dir.string());
  }
  WriteTrainResults(o.resume.empty() ? "whirl train --config " + o.config + " --out " + o.out
                                     : "whirl train --resume " + o.resume,
                    e, config, *setup, records, dir);
  std::printf("wrote results.json, learning_curve.png and the experiment to %s (%.0f s)\n", dir.string().c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return 0;
}

}  // namespace

void AddTrainCommand(CLI::App& app, int* exit_code) {
  CLI::App* cmd = app.add_subcommand("train", "WHIRL on your own tasks (exp.yaml); --resume continues a stopped run");
  auto o = std::make_shared<TrainOptions>();
  cmd->add_option("--config", o->config, "The experiment (YAML; assets/config/experiment.yaml is an example)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Folder for the experiment");
  cmd->add_option("--resume", o->resume, "Continue the experiment in this folder")->check(CLI::ExistingDirectory);
  cmd->callback([=] { *exit_code = RunTrain(*o); });
}

}  // namespace whirl::apps
