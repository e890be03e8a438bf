#pragma once
// The files a study ends with — results.json, summary.md, learning_curves.png — and its table on
// stdout, from its seeds' results: the same for a study run on one machine and for the merge of
// a study's cells (docs/cluster.md).

#include <filesystem>
#include <string>
#include <vector>

#include "study_options.h"
#include "whirl/sim/study.h"

namespace whirl::apps {

/// Writes the study's files into `out`; `seconds` and `time_note` make summary.md's time.
void WriteStudyOutputs(const StudyOptions& options, const learner::WhirlConfig& base,
                       const std::vector<sim::StudyMethod>& methods,
                       const std::vector<sim::StudySeedResult>& results, int seconds,
                       const std::string& time_note, const std::filesystem::path& out);

}  // namespace whirl::apps
