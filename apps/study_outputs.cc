#include "study_outputs.h"

#include <cstdio>

#include "plot.h"
#include "whirl/common/file_io.h"

namespace whirl::apps {
namespace {

// The Table 1 shape on stdout: a row per method, the last iteration's rate per type and split.
void PrintStudyTable(const std::vector<sim::StudyMethod>& methods, const sim::StudyTables& tables) {
  std::printf("\n%-18s", "method");
  for (const sim::StudyCell& c : tables.cells) std::printf(" %18s", c.key().c_str());
  std::printf("\n");
  for (const sim::StudyMethod& m : methods) {
    std::printf("%-18s", m.name.c_str());
    for (const sim::StudyCell& c : tables.cells) {
      std::printf(" %18s", tables.rates.at(m.name).at(c.key()).c_str());
    }
    std::printf("\n");
  }
}

}  // namespace

void WriteStudyOutputs(const StudyOptions& options, const learner::WhirlConfig& base,
                       const std::vector<sim::StudyMethod>& methods,
                       const std::vector<sim::StudySeedResult>& results, int seconds,
                       const std::string& time_note, const std::filesystem::path& out) {
  const std::string command = StudyCommandText(options);
  Json json = sim::StudyResults(results, methods, base, command);
  json["about"]["session_gap"] = !options.no_session_gap;
  const sim::StudyTables tables = sim::AddStudyIntervals(json, results, methods);
  WriteTextFileAtomically(out / "results.json", json.dump(2) + "\n");
  std::vector<std::string> names;
  for (const sim::StudyMethod& m : methods) names.push_back(m.name);
  // The paper's Table 1 (Bahl et al. 2022, training instances, a real Stretch, 30 trials each),
  // drawn at the last iteration beside the study's curves.
  const ReferenceValues table1 = {{"WHIRL", {{"drawer", 0.83}, {"door", 0.92}}},
                                  {"no exploration", {{"drawer", 0.60}, {"door", 0.73}}},
                                  {"no agent-agnostic", {{"drawer", 0.47}, {"door", 0.53}}},
                                  {"BC", {{"drawer", 0.53}, {"door", 0.30}}}};
  DrawLearningCurves(json, names, "whirl study: success per iteration, pooled over seeds", base.iterations,
                     out / "learning_curves.png", table1, "paper, Table 1");
  PrintStudyTable(methods, tables);
  WriteTextFileAtomically(out / "summary.md", sim::StudySummaryMarkdown(command, seconds, base.iterations, methods,
                                                                        tables, 2000, time_note));
}

}  // namespace whirl::apps
