#pragma once
// `whirl study`'s options as the command line gives them, and as the study's folder keeps them
// (study.json, docs/file-formats.md) so that every cell of a study run apart and its merge read
// the same parameters (docs/cluster.md).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "whirl/learner/whirl.h"

namespace whirl::apps {

struct StudyOptions {
  int seeds = 3;
  std::uint64_t first_seed = 0;
  std::string out;
  std::string config;
  std::string tasks_dir = std::string(WHIRL_ASSETS_DIR) + "/tasks";
  std::vector<std::string> tasks;  // names; empty: every task in tasks_dir
  std::vector<std::string> task_files;  // when set (a saved study), the files themselves
  std::vector<std::string> methods = {"WHIRL", "no exploration", "no agent-agnostic", "BC"};
  int threads = 2;
  bool quick = false;
  bool no_session_gap = false;
  // A study on a Slurm cluster (apps/study_slurm.h).
  bool slurm = false;
  bool slurm_script_only = false;
  std::vector<std::string> slurm_options;  // extra #SBATCH lines, e.g. --partition=cpu
  int cell = -1;
  std::string merge;
  bool slurm_resubmit = false;
};

/// WHIRL's parameters: --config's, or the defaults, with --quick's overrides.
learner::WhirlConfig StudyBaseConfig(const StudyOptions& o);
/// The task files, in the order given (every task of --tasks-dir when --tasks is empty).
std::vector<std::filesystem::path> StudyTaskFiles(const StudyOptions& o);
/// The command results.json and summary.md name.
std::string StudyCommandText(const StudyOptions& o);
/// Tag views per calibration.
inline int StudyCalibrationPoses(const StudyOptions& o) { return o.quick ? 12 : 20; }

/// What every cell and the merge must agree on: seeds, first_seed, config (the copy's name in the
/// folder, or null), tasks (absolute files), methods, quick, session_gap.
nlohmann::ordered_json StudyJson(const StudyOptions& o);
/// Writes `o.out`/study.json, and --config copied to `o.out`/study-whirl.yaml; returns the
/// options as LoadStudy will read them. With `refuse_other`, throws std::invalid_argument
/// naming study.json (and the first field that differs) when the folder holds another study.
StudyOptions SaveStudy(const StudyOptions& o, bool refuse_other);
/// The study saved in `dir`; throws std::invalid_argument naming the file and field.
StudyOptions LoadStudy(const std::filesystem::path& dir);

}  // namespace whirl::apps
