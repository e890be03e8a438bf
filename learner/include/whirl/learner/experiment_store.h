#pragma once
/// @file An experiment's folder (docs/file-formats.md, "The experiment folder"; docs/learner.md,
/// "Experiment store"): an append-only record of every sample and its outcome, `record.jsonl`, one
/// JSON object per line, each line made durable (written and fsync'ed) before the next sample
/// starts, and a checkpoint folder per iteration, `checkpoints/iter_NNN/`, written under a
/// temporary name and renamed when complete. A crash (kill -9) at any moment therefore loses at
/// most the sample in flight: a torn last line is cut off when the folder is opened again, and a
/// checkpoint either exists whole or not at all.

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "whirl/twin/action.h"

namespace whirl::learner {

/// One sample: where it came from, what the screen said, what happened. Numbers are written in the
/// shortest form that reads back bit-identical (NaN as null).
struct SampleRecord {
  int iteration = 0;
  std::string task;
  /// Which of the iteration's M samples of the task (0..M-1), and which draw for it: attempt 0 is
  /// the first, attempt k the k-th replacement after the screen rejected the previous.
  int index = 0;
  int attempt = 0;
  /// "gaussian" (iteration 0), "pi", "pi_exp", "bc" or "prior".
  std::string policy;
  twin::PsiArray delta_psi{};  // ΔΨ in scaled units (WhirlConfig::psi_scale)
  twin::Psi psi;               // the executed (or rejected) Ψ = prior + ΔΨ · psi_scale
  /// The screen: "ok" or its reason code, with step, link and detail.
  std::string verdict = "ok";
  int verdict_step = -1;
  std::string verdict_link;
  std::string verdict_detail;
  bool executed = false;
  /// ‖Φ(V) − Φ(R)‖ and the change score; NaN when not executed.
  double cost = 0.0;
  double change = 0.0;
  bool stopped = false;
  std::string stop_reason;
  /// Evaluation only (the simulator's success label; absent on a real robot).
  std::optional<bool> success;
  /// The episode's video, relative to the experiment folder ("" when not kept).
  std::string video;
  /// Why the robot could not execute a sample the screen passed (the link lost, the runstop
  /// pressed, not homed: twin::RobotUnavailable); "" otherwise. Such a record is kept in the
  /// file but stands for nothing: a resumed run executes the sample again (docs/learner.md,
  /// "When the robot is lost").
  std::string robot_error;
};

/// The record's line for `r` (no newline): keys in a fixed order, so that two runs that drew the
/// same samples write the same bytes.
std::string SampleRecordJson(const SampleRecord& r);
/// Parses one line; throws std::invalid_argument naming `where` and the field.
SampleRecord ParseSampleRecord(const std::string& line, const std::string& where);

class ExperimentStore {
 public:
  /// A new experiment in `dir`: creates it; throws std::invalid_argument when it already holds a
  /// record (use Resume).
  static ExperimentStore Create(const std::filesystem::path& dir);
  /// An existing experiment: reads record.jsonl; a last line without its newline, or that is not
  /// valid JSON, is the sample a crash interrupted and is cut off the file (torn_bytes() says how
  /// much). Any other bad line is an error naming the file and line. Temporary checkpoint folders
  /// left by a crash are removed.
  static ExperimentStore Resume(const std::filesystem::path& dir);

  ExperimentStore(ExperimentStore&&) noexcept;
  ExperimentStore& operator=(ExperimentStore&&) noexcept;
  ~ExperimentStore();

  const std::filesystem::path& dir() const { return dir_; }
  const std::vector<SampleRecord>& records() const { return records_; }
  std::size_t torn_bytes() const { return torn_bytes_; }

  /// Appends the record and makes it durable before returning (write, fsync). Throws
  /// std::runtime_error naming the file when it cannot.
  void Append(const SampleRecord& record);

  /// checkpoints/iter_NNN (whether or not it exists).
  std::filesystem::path CheckpointDir(int iteration) const;
  bool HasCheckpoint(int iteration) const;
  /// Calls `write(tmp)` to fill a fresh temporary folder, fsyncs its files and renames it to
  /// CheckpointDir(iteration). Throws what `write` throws (the temporary is removed), and
  /// std::invalid_argument when the checkpoint exists.
  void WriteCheckpoint(int iteration,
                       const std::function<void(const std::filesystem::path& tmp)>& write);

 private:
  explicit ExperimentStore(std::filesystem::path dir);
  std::filesystem::path dir_;
  std::vector<SampleRecord> records_;
  std::size_t torn_bytes_ = 0;
  int fd_ = -1;  // record.jsonl, open for appending
};

}  // namespace whirl::learner
