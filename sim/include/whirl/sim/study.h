#pragma once
/// @file `whirl study`'s logic (docs/learner.md, "whirl study"; the figures: docs/results.md):
/// WHIRL, its ablations and behaviour cloning — the paper's Table 1 — in the simulated kitchen,
/// over seeds, on train and test instances. Per seed every task is calibrated from its own tag
/// views and its prior extracted from its own demonstration; then each method is trained on each
/// task type in its own experiment folder (an interrupted study resumes). The seeds' counts are
/// pooled into results.json, with intervals from resampled instance-runs, and summary.md.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "whirl/learner/evaluation.h"
#include "whirl/learner/whirl.h"
#include "whirl/sim/setup.h"

namespace whirl::sim {

/// A column of the study: WHIRL, an ablation or behaviour cloning.
struct StudyMethod {
  std::string name;
  learner::WhirlConfig config;
  /// Its iteration 0 is WHIRL's (the same draws and cost): copied from WHIRL's record and
  /// replayed, which checks that it is.
  bool shares_iteration0 = false;
};

/// The methods `names` from `base`: "WHIRL" (base), "no exploration" (p = 0), "no
/// agent-agnostic" (raw videos) and "BC" (behaviour cloning, at most 2 iterations). Throws
/// std::invalid_argument naming an unknown method.
std::vector<StudyMethod> StudyMethods(const learner::WhirlConfig& base,
                                      const std::vector<std::string>& names);

/// A folder name for a method: lower case, every character but letters and digits '_'.
std::string MethodSlug(const std::string& name);

/// One seed's counts.
struct StudySeedResult {
  std::uint64_t seed = 0;
  /// method → type → split → counts per iteration.
  std::map<std::string, TypeCounts> by_method;
  /// method → task → counts per iteration.
  std::map<std::string, RecordCounts> instances;
  /// method → type → split → the last iteration of each instance-run, in the setup's order.
  std::map<std::string, std::map<std::string, std::map<std::string, std::vector<learner::RunCount>>>>
      runs;
  Json prior;
};

struct StudySeedCallbacks {
  /// A line for a person (may be empty).
  std::function<void(const std::string&)> print;
  /// Once the seed's setup is made, before any experiment runs (may be empty).
  std::function<void(const SimSetup&)> on_setup;
  /// Samples newly done (counting replayed ones), as they are (may be empty).
  std::function<void(int)> on_samples;
};

/// The seed's setup in `dir`/calibration (calibration_poses tag views a task), then every method
/// on every task type, each in `dir`/<method slug>/<type> (resumed when there). The type's learner
/// seed is DeriveSeed(seed, {type index}), so the types' draws are independent.
StudySeedResult RunStudySeed(std::uint64_t seed, const std::vector<std::filesystem::path>& task_files,
                             const std::vector<StudyMethod>& methods, const learner::VideoEncoder& encoder,
                             const std::filesystem::path& dir, int calibration_poses, bool session_gap,
                             const StudySeedCallbacks& callbacks = {});
/// RunStudySeed with the setup in `calibration_dir` instead of `dir`/calibration (a study cell's
/// own: sim/study_cells.h).
StudySeedResult RunStudySeedIn(std::uint64_t seed, const std::vector<std::filesystem::path>& task_files,
                               const std::vector<StudyMethod>& methods, const learner::VideoEncoder& encoder,
                               const std::filesystem::path& dir, const std::filesystem::path& calibration_dir,
                               int calibration_poses, bool session_gap, const StudySeedCallbacks& callbacks = {});

/// results.json before the intervals: about {command, note, seeds, iterations, samples,
/// test_samples, per_seed}, and per method type → split → the rates pooled over seeds (every
/// executed sample weighs the same).
Json StudyResults(const std::vector<StudySeedResult>& seeds, const std::vector<StudyMethod>& methods,
                  const learner::WhirlConfig& base, const std::string& command);

/// A (type, split) column of the tables.
struct StudyCell {
  std::string type, split;
  std::string key() const { return type + "/" + split; }
};
/// method → cell key → text, for summary.md's tables.
using StudyCellTable = std::map<std::string, std::map<std::string, std::string>>;

struct StudyTables {
  std::vector<StudyCell> cells;
  StudyCellTable rates;        // last iteration (iteration 0)
  StudyCellTable intervals;    // last iteration and its 95 % interval
  StudyCellTable differences;  // WHIRL − method, paired
};

/// Adds about.intervals (each method's last-iteration rate with a 95 % percentile interval from
/// `resamples` resamples of the instance-runs) and about.differences (WHIRL − method, paired on
/// the same runs) to `results`, and returns the tables' cells. Runs in which nothing executed are
/// left out of a method's column.
StudyTables AddStudyIntervals(Json& results, const std::vector<StudySeedResult>& seeds,
                              const std::vector<StudyMethod>& methods, int resamples = 2000);

/// summary.md: the command and its time (`seconds`, then `time_note` when not empty: how a merged
/// study's time was counted), the rate table, the interval table, the differences.
std::string StudySummaryMarkdown(const std::string& command, int seconds, int iterations,
                                 const std::vector<StudyMethod>& methods, const StudyTables& tables,
                                 int resamples = 2000, const std::string& time_note = "");

/// A rate as "NN %", or "—" for null.
std::string Percent(const Json& rate);

}  // namespace whirl::sim
