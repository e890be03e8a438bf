#pragma once
/// @file A study cut into cells, one (seed, method) each, that run apart — the tasks of a Slurm
/// job array (docs/cluster.md) — and are merged into the seeds' results exactly as the
/// single-machine study holds them. A cell runs its method on every task type of its seed in
/// the same experiment folders as the single-machine study (each resumed when there), with its
/// own setup, and writes its counts to its cell.json last: a cell without one is not done.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "whirl/sim/study.h"

namespace whirl::sim {

/// A cell of a study: a seed and a method.
struct StudyCellId {
  std::uint64_t seed = 0;
  std::string method;
};

/// The study's cells, seed-major: cell i is seed first_seed + i / methods, method i % methods.
std::vector<StudyCellId> StudyCellIds(std::uint64_t first_seed, int seeds,
                                      const std::vector<StudyMethod>& methods);

/// "cell 3 (seed 1, BC)" — how errors and logs name a cell.
std::string DescribeCell(const StudyCellId& cell, int index);

/// The cell's folder, `out`/seed_<seed>/<method slug>, and the file that says it is done.
std::filesystem::path CellDir(const std::filesystem::path& out, const StudyCellId& cell);
std::filesystem::path CellFile(const std::filesystem::path& out, const StudyCellId& cell);

/// Runs one cell: RunStudySeed with `method` alone, the setup in the cell's folder/calibration
/// (cells of one seed may run at once). A method that shares WHIRL's iteration 0 draws its own
/// here: the same records, since every draw is seeded from (seed, iteration, task, sample,
/// attempt). Prints a line per experiment it resumes. Then writes cell.json with `study` (the
/// study's options, which the merge checks) and the cell's wall time.
StudySeedResult RunStudyCell(const StudyCellId& cell, const std::vector<std::filesystem::path>& task_files,
                             const StudyMethod& method, const learner::VideoEncoder& encoder,
                             const std::filesystem::path& out, int calibration_poses, bool session_gap,
                             const Json& study, const StudySeedCallbacks& callbacks = {});

/// A cell's run: wall and CPU seconds (of the process: the encoder's threads count).
struct CellTime {
  double wall = 0.0, cpu = 0.0;
};

/// Writes `method`'s part of a seed's result to the cell's cell.json (atomically): the
/// single-machine study writes them too (without a time), so that its folder merges like a
/// cluster's.
void WriteCellResult(const std::filesystem::path& out, const StudySeedResult& seed_result,
                     const std::string& method, const Json& study, std::optional<CellTime> time);

/// The indices of the cells without a cell.json, or whose cell.json is of another study.
std::vector<int> MissingCells(const std::filesystem::path& out, const std::vector<StudyCellId>& cells,
                              const Json& study);

/// Every seed's result read back from its cells' files, in seed order, and the cells' wall
/// times summed (those that have one). Throws std::runtime_error naming every missing or
/// incomplete cell, or a cell.json of another study, or two cells of a seed that disagree on its
/// prior.
struct MergedCells {
  std::vector<StudySeedResult> seeds;
  double cell_seconds = 0.0;
};
MergedCells MergeStudyCells(const std::filesystem::path& out, const std::vector<StudyCellId>& cells,
                            const Json& study);

}  // namespace whirl::sim
