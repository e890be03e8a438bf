// `whirl study --slurm`, `--cell` and `--merge`: the job scripts, sbatch, a cell's run and the
// merge; the cells and their merge themselves are sim/study_cells.h.

#include "study_slurm.h"

#include <sys/stat.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "progress.h"
#include "study_outputs.h"
#include "whirl/common/file_io.h"
#include "whirl/learner/evaluation.h"
#include "whirl/sim/study_cells.h"
#include "whirl/sim/task.h"

namespace whirl::apps {
namespace {

namespace fs = std::filesystem;

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// "0-3,5,7-8": the array indices Slurm runs.
std::string ArrayList(const std::vector<int>& indices) {
  std::string list;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    list += (list.empty() ? "" : ",") + std::to_string(indices[i]) + (j > i ? "-" + std::to_string(indices[j]) : "");
    i = j + 1;
  }
  return list;
}

void WriteScript(const fs::path& file, const std::string& text) {
  WriteTextFileAtomically(file, text);
  fs::permissions(file, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
}

// DIR/slurm/cells.sh (an array task per cell) and merge.sh.
void WriteJobScripts(const fs::path& dir, const std::vector<std::string>& slurm_options) {
  const std::string whirl = fs::canonical("/proc/self/exe").string();
  const fs::path slurm = dir / "slurm";
  std::string extra;
  for (const std::string& s : slurm_options) extra += "#SBATCH " + s + "\n";
  WriteScript(slurm / "cells.sh",
              "#!/bin/bash\n"
              "# Written by `whirl study --slurm` (docs/cluster.md): array task I runs cell I of the study in\n"
              "# " + dir.string() + " (resuming its experiments when they are there).\n"
              "#SBATCH --job-name=whirl-cells\n"
              "#SBATCH --output=" + (slurm / "cell_%a.out").string() + "\n"
              "#SBATCH --open-mode=append\n"
              "#SBATCH --ntasks=1\n"
              "#SBATCH --cpus-per-task=1\n"
              "#SBATCH --requeue\n" + extra +
              "exec " + ShellQuote(whirl) + " study --cell \"$SLURM_ARRAY_TASK_ID\" --out " + ShellQuote(dir.string()) +
              "\n");
  WriteScript(slurm / "merge.sh",
              "#!/bin/bash\n"
              "# Written by `whirl study --slurm` (docs/cluster.md): after the cells' array job, merges them into\n"
              "# results.json and summary.md; cells not done are submitted again with a new merge job (at most " +
                  std::to_string(kSlurmResubmissions) + " times).\n"
              "#SBATCH --job-name=whirl-merge\n"
              "#SBATCH --output=" + (slurm / "merge.out").string() + "\n"
              "#SBATCH --open-mode=append\n"
              "#SBATCH --ntasks=1\n"
              "#SBATCH --cpus-per-task=1\n" + extra +
              "exec " + ShellQuote(whirl) + " study --merge " + ShellQuote(dir.string()) + " --slurm-resubmit\n");
}

// Runs sbatch --parsable with `args`; returns the job id. Throws std::runtime_error with its output.
std::string Sbatch(const std::string& args) {
  const std::string command = "sbatch --parsable " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("cannot run sbatch");
  std::string output;
  char buffer[512];
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  const int status = pclose(pipe);
  while (!output.empty() && (output.back() == '\n' || output.back() == '\r')) output.pop_back();
  if (status != 0) {
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
      throw std::runtime_error("sbatch not found: is Slurm's client installed? (--slurm-script-only writes the "
                               "scripts without submitting)");
    }
    throw std::runtime_error("`" + command + "` failed: " + output);
  }
  const std::string last = output.substr(output.find_last_of('\n') + 1);
  return last.substr(0, last.find(';'));
}

std::string NowText() {
  const std::time_t t = std::time(nullptr);
  char text[64];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%S", std::localtime(&t));
  return text;
}

int Submissions(const fs::path& dir) {
  std::ifstream in(dir / "slurm" / "submissions.log");
  int n = 0;
  for (std::string line; std::getline(in, line);) n += !line.empty();
  return n;
}

// The cells `missing` as an array job and the merge job after it (or the merge alone).
void Submit(const fs::path& dir, const std::vector<int>& missing) {
  const fs::path slurm = dir / "slurm";
  std::string what, dependency;
  if (!missing.empty()) {
    const std::string cells = Sbatch("--array=" + ArrayList(missing) + " " + ShellQuote((slurm / "cells.sh").string()));
    what = "cells job " + cells + " (array " + ArrayList(missing) + "), ";
    dependency = "--dependency=afterany:" + cells + " ";
  }
  what += "merge job " + Sbatch(dependency + ShellQuote((slurm / "merge.sh").string()));
  std::ofstream(slurm / "submissions.log", std::ios::app) << NowText() << ": " << what << "\n";
  std::printf("whirl study: submitted %s\n", what.c_str());
}

}  // namespace

void SubmitStudyToSlurm(const StudyOptions& given) {
  StudyOptions o = given;
  o.out = fs::absolute(o.out).lexically_normal().string();
  if (o.out.find_first_of(" \t\n'\"%") != std::string::npos) {
    throw std::invalid_argument("--out '" + o.out + "': a Slurm study's folder may not hold blanks, quotes or %");
  }
  if (o.seeds < 1) throw std::invalid_argument("--seeds must be >= 1");
  // Everything a cell reads checked here, before anything is submitted.
  const learner::WhirlConfig base = StudyBaseConfig(o);
  const std::vector<sim::StudyMethod> methods = sim::StudyMethods(base, o.methods);
  for (const fs::path& f : StudyTaskFiles(o)) sim::LoadTaskYaml(f);
  learner::MakeEncoder(base.encoder);
  const StudyOptions saved = SaveStudy(o, true);
  const std::vector<sim::StudyCellId> cells = sim::StudyCellIds(saved.first_seed, saved.seeds, methods);
  const fs::path dir(o.out);
  WriteJobScripts(dir, o.slurm_options);
  const std::vector<int> missing = sim::MissingCells(dir, cells, StudyJson(saved));
  std::printf("whirl study: %zu cells (%d seeds x %zu methods), %zu not done; scripts in %s\n", cells.size(),
              saved.seeds, methods.size(), missing.size(), (dir / "slurm").string().c_str());
  if (o.slurm_script_only) {
    const std::string cells_sh = ShellQuote((dir / "slurm" / "cells.sh").string());
    std::printf("submit them with:\n  sbatch --parsable --array=%s %s\n"
                "  sbatch --dependency=afterany:<that job id> %s\n",
                ArrayList(missing).c_str(), cells_sh.c_str(), ShellQuote((dir / "slurm" / "merge.sh").string()).c_str());
    return;
  }
  Submit(dir, missing);
  std::printf("whirl study: the merge job writes %s/results.json and summary.md; logs in %s\n", o.out.c_str(),
              (dir / "slurm").string().c_str());
}

void RunStudyCellCommand(const StudyOptions& given) {
  if (given.out.empty()) throw std::invalid_argument("--cell needs --out DIR (the study's folder)");
  const fs::path dir(given.out);
  const StudyOptions o = LoadStudy(dir);
  const learner::WhirlConfig base = StudyBaseConfig(o);
  const std::vector<sim::StudyMethod> methods = sim::StudyMethods(base, o.methods);
  const std::vector<sim::StudyCellId> cells = sim::StudyCellIds(o.first_seed, o.seeds, methods);
  if (given.cell < 0 || given.cell >= static_cast<int>(cells.size())) {
    throw std::invalid_argument("--cell " + std::to_string(given.cell) + ": the study in " + dir.string() + " has " +
                                std::to_string(cells.size()) + " cells (0.." + std::to_string(cells.size() - 1) + ")");
  }
  const sim::StudyCellId& cell = cells[given.cell];
  const sim::StudyMethod& method = methods[given.cell % methods.size()];
  const std::unique_ptr<learner::VideoEncoder> encoder = learner::MakeEncoder(base.encoder);
  std::printf("whirl study --cell: %s of %s, started %s; encoder %s\n", sim::DescribeCell(cell, given.cell).c_str(),
              dir.string().c_str(), NowText().c_str(), learner::Describe(base.encoder).c_str());
  std::fflush(stdout);
  std::unique_ptr<Progress> progress;
  int done = 0;
  sim::StudySeedCallbacks callbacks;
  callbacks.print = [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  callbacks.on_setup = [&](const sim::SimSetup& setup) {
    progress = std::make_unique<Progress>("samples", sim::SamplesPerRun(method.config, setup));
  };
  callbacks.on_samples = [&](int d) { progress->Update(done += d); };
  const auto start = std::chrono::steady_clock::now();
  sim::RunStudyCell(cell, StudyTaskFiles(o), method, *encoder, dir, StudyCalibrationPoses(o), !o.no_session_gap,
                    StudyJson(o), callbacks);
  std::printf("whirl study --cell: %s done in %.0f s; wrote %s\n", sim::DescribeCell(cell, given.cell).c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
              sim::CellFile(dir, cell).string().c_str());
}

void MergeStudyCommand(const StudyOptions& given) {
  const fs::path dir(given.merge);
  const StudyOptions o = LoadStudy(dir);
  const learner::WhirlConfig base = StudyBaseConfig(o);
  const std::vector<sim::StudyMethod> methods = sim::StudyMethods(base, o.methods);
  const std::vector<sim::StudyCellId> cells = sim::StudyCellIds(o.first_seed, o.seeds, methods);
  const nlohmann::ordered_json study = StudyJson(o);
  if (given.slurm_resubmit) {
    const std::vector<int> missing = sim::MissingCells(dir, cells, study);
    const int round = Submissions(dir);
    if (!missing.empty() && round <= kSlurmResubmissions) {
      std::printf("whirl study --merge: %s: cells not done: %zu (%s); submitting them again (resubmission %d of %d)\n",
                  NowText().c_str(), missing.size(), ArrayList(missing).c_str(), round, kSlurmResubmissions);
      Submit(dir, missing);
      return;
    }
  }
  const sim::MergedCells merged = sim::MergeStudyCells(dir, cells, study);
  const std::string note = "of the cells' own wall times, summed (whirl study --merge of " +
                           std::to_string(cells.size()) + " cells)";
  WriteStudyOutputs(o, base, methods, merged.seeds, static_cast<int>(std::lround(merged.cell_seconds)), note, dir);
  std::printf("\nwhirl study --merge: %zu cells merged; wrote results.json, summary.md and learning_curves.png to %s\n",
              cells.size(), dir.string().c_str());
}

}  // namespace whirl::apps
