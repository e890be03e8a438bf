#pragma once
// `whirl study` on a Slurm cluster (docs/cluster.md): the study saved in its folder, a job array
// of cells (one (seed, method) each, resumable) and a merge job that depends on it; the cell and
// the merge as commands of their own.

#include "study_options.h"

namespace whirl::apps {

/// `whirl study --slurm --out DIR ...`: saves the study in DIR (refusing another one there),
/// writes DIR/slurm/cells.sh and merge.sh and, unless --slurm-script-only, submits the cells
/// not done as an array job and the merge job after it with sbatch, then returns.
void SubmitStudyToSlurm(const StudyOptions& o);

/// `whirl study --cell I --out DIR`: runs cell I of the study saved in DIR (resuming it).
void RunStudyCellCommand(const StudyOptions& o);

/// `whirl study --merge DIR`: the cells' results into DIR/results.json, summary.md and
/// learning_curves.png; refuses (std::runtime_error, exit 2) naming every cell not done. With
/// --slurm-resubmit (the merge job) the cells not done are submitted again with a new merge job
/// instead, at most kSlurmResubmissions times.
void MergeStudyCommand(const StudyOptions& o);
inline constexpr int kSlurmResubmissions = 3;

}  // namespace whirl::apps
