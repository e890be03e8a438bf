#include "whirl/sim/study_cells.h"

#include <chrono>
#include <ctime>
#include <fstream>
#include <optional>
#include <stdexcept>

#include "whirl/common/file_io.h"

namespace whirl::sim {

namespace fs = std::filesystem;

std::vector<StudyCellId> StudyCellIds(std::uint64_t first_seed, int seeds,
                                      const std::vector<StudyMethod>& methods) {
  std::vector<StudyCellId> cells;
  for (int i = 0; i < seeds; ++i) {
    for (const StudyMethod& m : methods) cells.push_back({first_seed + static_cast<std::uint64_t>(i), m.name});
  }
  return cells;
}

std::string DescribeCell(const StudyCellId& cell, int index) {
  return "cell " + std::to_string(index) + " (seed " + std::to_string(cell.seed) + ", " + cell.method + ")";
}

fs::path CellDir(const fs::path& out, const StudyCellId& cell) {
  return out / ("seed_" + std::to_string(cell.seed)) / MethodSlug(cell.method);
}

fs::path CellFile(const fs::path& out, const StudyCellId& cell) { return CellDir(out, cell) / "cell.json"; }

namespace {

Json CountsJson(const std::vector<Counts>& per) {
  Json a = Json::array();
  for (const Counts& c : per) {
    Json screened = Json::object();
    for (const auto& [reason, n] : c.screened_out) screened[reason] = n;
    a.push_back({{"executed", c.executed}, {"success", c.success}, {"screened_out", screened}});
  }
  return a;
}

std::vector<Counts> ParseCounts(const Json& a) {
  std::vector<Counts> per;
  for (const Json& j : a) {
    Counts c;
    c.executed = j.at("executed").get<int>();
    c.success = j.at("success").get<int>();
    for (const auto& [reason, n] : j.at("screened_out").items()) c.screened_out[reason] = n.get<int>();
    per.push_back(c);
  }
  return per;
}

// One method's part of a seed's result as cell.json holds it.
Json MethodJson(const StudySeedResult& r, const std::string& method) {
  Json j;
  for (const auto& [type, splits] : r.by_method.at(method)) {
    for (const auto& [split, per] : splits) j["by_type"][type][split] = CountsJson(per);
  }
  for (const auto& [task, per] : r.instances.at(method)) j["instances"][task] = CountsJson(per);
  for (const auto& [type, splits] : r.runs.at(method)) {
    for (const auto& [split, runs] : splits) {
      Json a = Json::array();
      for (const learner::RunCount& c : runs) a.push_back({c.successes, c.executed});
      j["runs"][type][split] = a;
    }
  }
  return j;
}

void AddMethod(const Json& j, const std::string& method, StudySeedResult& r) {
  TypeCounts& by_type = r.by_method[method];
  for (const auto& [type, splits] : j.at("by_type").items()) {
    for (const auto& [split, per] : splits.items()) by_type[type][split] = ParseCounts(per);
  }
  r.instances[method];
  if (j.contains("instances")) {
    for (const auto& [task, per] : j.at("instances").items()) r.instances[method][task] = ParseCounts(per);
  }
  for (const auto& [type, splits] : j.at("runs").items()) {
    for (const auto& [split, runs] : splits.items()) {
      auto& v = r.runs[method][type][split];
      for (const Json& c : runs) v.push_back({c.at(0).get<int>(), c.at(1).get<int>()});
    }
  }
}

Json ReadJson(const fs::path& file) {
  const std::string text = ReadTextFile(file);
  try {
    return Json::parse(text);
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": not JSON: " + e.what());
  }
}

// The cell's cell.json when the cell is done: there, and written for `study`.
std::optional<Json> DoneCell(const fs::path& out, const StudyCellId& cell, const Json& study) {
  const fs::path file = CellFile(out, cell);
  if (!fs::exists(file)) return std::nullopt;
  Json j = ReadJson(file);
  if (j.value("study", Json()) != study) return std::nullopt;
  return j;
}

// The experiments a cell resumes: each type's folder that holds a record, and its samples.
void PrintResumed(const fs::path& cell_dir, const std::string& name,
                  const std::function<void(const std::string&)>& print) {
  if (!print || !fs::is_directory(cell_dir)) return;
  for (const fs::directory_entry& e : fs::directory_iterator(cell_dir)) {
    const fs::path record = e.path() / "record.jsonl";
    if (!fs::exists(record)) continue;
    std::ifstream in(record);
    int lines = 0;
    for (std::string line; std::getline(in, line);) ++lines;
    print("  " + name + ": resuming " + e.path().filename().string() + " from its record (" +
          std::to_string(lines) + " samples)");
  }
}

}  // namespace

void WriteCellResult(const fs::path& out, const StudySeedResult& seed_result, const std::string& method,
                     const Json& study, std::optional<CellTime> time) {
  Json j;
  j["seed"] = seed_result.seed;
  j["method"] = method;
  j["study"] = study;
  j["seconds"] = time ? Json(time->wall) : Json(nullptr);
  j["cpu_seconds"] = time ? Json(time->cpu) : Json(nullptr);
  j["prior"] = seed_result.prior;
  j["counts"] = MethodJson(seed_result, method);
  WriteTextFileAtomically(CellFile(out, {seed_result.seed, method}), j.dump(1) + "\n");
}

StudySeedResult RunStudyCell(const StudyCellId& cell, const std::vector<fs::path>& task_files,
                             const StudyMethod& method, const learner::VideoEncoder& encoder,
                             const fs::path& out, int calibration_poses, bool session_gap, const Json& study,
                             const StudySeedCallbacks& callbacks) {
  if (method.name != cell.method) throw std::invalid_argument("cell of " + cell.method + " given " + method.name);
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  const fs::path dir = CellDir(out, cell);
  PrintResumed(dir, "seed " + std::to_string(cell.seed) + ", " + cell.method, callbacks.print);
  const StudySeedResult r = RunStudySeedIn(cell.seed, task_files, {method}, encoder, dir.parent_path(),
                                           dir / "calibration", calibration_poses, session_gap, callbacks);
  const CellTime time{std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                      static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC};
  WriteCellResult(out, r, cell.method, study, time);
  return r;
}

std::vector<int> MissingCells(const fs::path& out, const std::vector<StudyCellId>& cells, const Json& study) {
  std::vector<int> missing;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!DoneCell(out, cells[i], study)) missing.push_back(static_cast<int>(i));
  }
  return missing;
}

MergedCells MergeStudyCells(const fs::path& out, const std::vector<StudyCellId>& cells, const Json& study) {
  std::vector<Json> done;  // each cell.json read once
  std::vector<int> missing;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    std::optional<Json> j = DoneCell(out, cells[i], study);
    if (!j) missing.push_back(static_cast<int>(i));
    else done.push_back(std::move(*j));
  }
  if (!missing.empty()) {
    std::string names;
    for (int i : missing) names += (names.empty() ? "" : ", ") + DescribeCell(cells[i], i);
    throw std::runtime_error(out.string() + ": " + std::to_string(missing.size()) + " of " +
                             std::to_string(cells.size()) + " cells not done (no cell.json of this study): " +
                             names);
  }
  MergedCells merged;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const fs::path file = CellFile(out, cells[i]);
    const Json& j = done[i];
    if (merged.seeds.empty() || merged.seeds.back().seed != cells[i].seed) {
      merged.seeds.emplace_back();
      merged.seeds.back().seed = cells[i].seed;
      merged.seeds.back().prior = j.at("prior");
    } else if (merged.seeds.back().prior != j.at("prior")) {
      throw std::runtime_error(file.string() + ": the prior differs from the other cells of seed " +
                               std::to_string(cells[i].seed));
    }
    try {
      AddMethod(j.at("counts"), cells[i].method, merged.seeds.back());
    } catch (const Json::exception& e) {
      throw std::runtime_error(file.string() + ": " + e.what());
    }
    if (j.at("seconds").is_number()) merged.cell_seconds += j.at("seconds").get<double>();
  }
  return merged;
}

}  // namespace whirl::sim
