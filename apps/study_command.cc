// `whirl study`: the command line, the threads and the printing; the study itself is
// sim/study.h. An interrupted study resumes: run the same command again. On a Slurm cluster
// (--slurm, --cell, --merge): apps/study_slurm.h.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "commands.h"
#include "progress.h"
#include "study_options.h"
#include "study_outputs.h"
#include "study_slurm.h"
#include "whirl/common/file_io.h"
#include "whirl/learner/evaluation.h"
#include "whirl/learner/experiment_store.h"
#include "whirl/learner/whirl.h"
#include "whirl/sim/setup.h"
#include "whirl/sim/study.h"
#include "whirl/sim/study_cells.h"
#include "whirl/sim/task.h"

namespace whirl::apps {
namespace {

namespace fs = std::filesystem;

// The seeds run on `options.threads` threads; each seed's counts, or the first seed's error.
std::vector<sim::StudySeedResult> RunSeeds(const StudyOptions& options,
                                           const std::vector<fs::path>& task_files,
                                           const std::vector<sim::StudyMethod>& methods,
                                           const learner::VideoEncoder& encoder, const fs::path& out,
                                           const std::function<void(const std::string&)>& print) {
  std::vector<sim::StudySeedResult> results(options.seeds);
  std::vector<std::string> errors(options.seeds);
  std::atomic<int> next{0};
  std::mutex progress_mutex;
  std::unique_ptr<Progress> progress;
  std::atomic<int> done{0};
  std::once_flag total_once;
  sim::StudySeedCallbacks callbacks;
  callbacks.print = print;
  callbacks.on_setup = [&](const sim::SimSetup& setup) {
    std::lock_guard<std::mutex> lock(progress_mutex);
    std::call_once(total_once, [&] {
      // Replayed samples (WHIRL's iteration 0 in the methods that share it) count as done.
      int total = 0;
      for (const sim::StudyMethod& m : methods) total += sim::SamplesPerRun(m.config, setup);
      progress = std::make_unique<Progress>("samples", total * options.seeds);
    });
  };
  callbacks.on_samples = [&](int d) {
    const int now = done.fetch_add(d) + d;
    std::lock_guard<std::mutex> lock(progress_mutex);
    progress->Update(now);
  };
  std::vector<std::thread> pool;
  const int threads = std::max(1, std::min(options.threads, options.seeds));
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      for (int i = next++; i < options.seeds; i = next++) {
        const std::uint64_t seed = options.first_seed + i;
        try {
          results[i] = sim::RunStudySeed(seed, task_files, methods, encoder,
                                         out / ("seed_" + std::to_string(seed)),
                                         StudyCalibrationPoses(options), !options.no_session_gap, callbacks);
        } catch (const std::exception& e) {
          errors[i] = e.what();
          print("seed " + std::to_string(seed) + " failed: " + e.what());
        }
      }
    });
  }
  for (std::thread& t : pool) t.join();
  for (int i = 0; i < options.seeds; ++i) {
    if (!errors[i].empty()) {
      throw std::runtime_error("seed " + std::to_string(options.first_seed + i) + ": " + errors[i]);
    }
  }
  return results;
}

void RunStudy(const StudyOptions& given) {
  const auto start = std::chrono::steady_clock::now();
  if (given.seeds < 1) throw std::invalid_argument("--seeds must be >= 1");
  const learner::WhirlConfig base = StudyBaseConfig(given);
  const std::vector<sim::StudyMethod> methods = sim::StudyMethods(base, given.methods);
  // One encoder for every seed and method (loaded before any work: a bad module stops it here).
  const std::unique_ptr<learner::VideoEncoder> encoder = learner::MakeEncoder(base.encoder);
  // Saved for `whirl study --merge` of this folder (docs/cluster.md).
  const StudyOptions options = SaveStudy(given, false);
  const std::vector<fs::path> task_files = StudyTaskFiles(options);
  const fs::path out(options.out);
  fs::create_directories(out);
  std::mutex print_mutex;
  auto print = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(print_mutex);
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  std::string names_text;
  for (const sim::StudyMethod& m : methods) names_text += (names_text.empty() ? "" : ", ") + m.name;
  print("whirl study: " + std::to_string(options.seeds) + " seeds, " + std::to_string(task_files.size()) +
        " tasks, methods: " + names_text + "; encoder " + learner::Describe(base.encoder));

  const std::vector<sim::StudySeedResult> results = RunSeeds(options, task_files, methods, *encoder, out, print);
  // A cell file per (seed, method), as a cluster's cells write them: `whirl study --merge` of
  // this folder gives these results again.
  for (const sim::StudySeedResult& r : results) {
    for (const sim::StudyMethod& m : methods) sim::WriteCellResult(out, r, m.name, StudyJson(options), std::nullopt);
  }
  const int seconds = static_cast<int>(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  WriteStudyOutputs(options, base, methods, results, seconds, "", out);
  std::printf("\nwrote results.json, summary.md, learning_curves.png and an experiment per seed and method to %s\n",
              out.string().c_str());
}

// A study on a Slurm cluster (docs/cluster.md).
void AddSlurmOptions(CLI::App* cmd, StudyOptions* o) {
  const std::string group = "On a Slurm cluster (docs/cluster.md)";
  CLI::Option* slurm = cmd->add_flag("--slurm", o->slurm,
                                     "Submit the study with sbatch: an array job of cells (seed, method) and a "
                                     "merge job after it; then return")->group(group);
  cmd->add_flag("--slurm-script-only", o->slurm_script_only,
                "Write the study and its job scripts into --out without submitting them")->group(group);
  cmd->add_option("--slurm-option", o->slurm_options,
                  "An #SBATCH line for both jobs, e.g. --slurm-option=--partition=cpu (repeatable)")
      ->group(group)->allow_extra_args(false);
  CLI::Option* cell = cmd->add_option("--cell", o->cell,
                                      "Run cell I of the study saved in --out (what each array task runs)")
                          ->group(group)->check(CLI::NonNegativeNumber);
  CLI::Option* merge = cmd->add_option("--merge", o->merge,
                                       "Merge the cells of the study in DIR into its results.json and summary.md")
                           ->group(group)->type_name("DIR");
  cmd->add_flag("--slurm-resubmit", o->slurm_resubmit,
                "With --merge (the merge job): submit cells not done again, with a new merge job, at most " +
                    std::to_string(kSlurmResubmissions) + " times")->group(group)->needs(merge);
  merge->excludes(slurm)->excludes(cell);
  cell->excludes(slurm);
}

}  // namespace

void AddStudyCommand(CLI::App& app, int* exit_code) {
  CLI::App* cmd = app.add_subcommand(
      "study", "WHIRL, its ablations and BC (the paper's Table 1) over seeds, on train and test instances");
  auto o = std::make_shared<StudyOptions>();
  cmd->add_option("--seeds", o->seeds, "Seeds (demonstrations, calibration views, learner)")->capture_default_str();
  cmd->add_option("--first-seed", o->first_seed, "First seed")
      ->check(kSeedValidator)->capture_default_str();
  cmd->add_option("--out", o->out, "Output folder (an interrupted study there is resumed)");
  cmd->add_option("--config", o->config, "WHIRL's parameters (YAML, as assets/config/whirl.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--tasks-dir", o->tasks_dir, "Folder of task YAMLs")->capture_default_str();
  cmd->add_option("--tasks", o->tasks, "Task names in --tasks-dir (default: all of them)")->delimiter(',');
  cmd->add_option("--methods", o->methods, "Methods, comma-separated")->delimiter(',')->capture_default_str();
  cmd->add_option("--threads", o->threads, "Seeds run in parallel")->capture_default_str();
  cmd->add_flag("--quick", o->quick, "2 iterations of 6 samples (3 per test task): a check, not a measurement");
  cmd->add_flag("--no-session-gap", o->no_session_gap,
                "The human's and the robot's sessions alike (the simulated kitchen before the gap)");
  AddSlurmOptions(cmd, o.get());
  cmd->callback([=] {
    if (!o->merge.empty()) {
      MergeStudyCommand(*o);
    } else if (o->out.empty()) {
      throw std::invalid_argument("--out is required (or --merge DIR)");
    } else if (o->cell >= 0) {
      RunStudyCellCommand(*o);
    } else if (o->slurm || o->slurm_script_only) {
      SubmitStudyToSlurm(*o);
    } else {
      RunStudy(*o);
    }
    *exit_code = 0;
  });
}

}  // namespace whirl::apps
