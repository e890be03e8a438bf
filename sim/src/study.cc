#include "whirl/sim/study.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "whirl/learner/experiment_store.h"

namespace whirl::sim {

namespace fs = std::filesystem;

std::vector<StudyMethod> StudyMethods(const learner::WhirlConfig& base,
                                      const std::vector<std::string>& names) {
  std::vector<StudyMethod> out;
  for (const std::string& n : names) {
    StudyMethod m{n, base, false};
    if (n == "WHIRL") {
    } else if (n == "no exploration") {
      m.config.explore_probability = 0.0;
      m.shares_iteration0 = true;
    } else if (n == "no agent-agnostic") {
      m.config.agent_agnostic = false;
    } else if (n == "BC") {
      m.config.behaviour_cloning = true;
      m.config.explore_probability = 0.0;
      m.config.iterations = std::min(2, base.iterations);
      m.shares_iteration0 = true;
    } else {
      throw std::invalid_argument("--methods: unknown method '" + n +
                                  "' (WHIRL, no exploration, no agent-agnostic, BC)");
    }
    out.push_back(m);
  }
  return out;
}

std::string MethodSlug(const std::string& name) {
  std::string s;
  for (char c : name) {
    s += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '_';
  }
  return s;
}

std::string Percent(const Json& rate) {
  return rate.is_null()
             ? std::string("—")
             : std::to_string(static_cast<int>(std::lround(100 * rate.get<double>()))) + " %";
}

namespace {

// The task types of a setup, in the order of its tasks.
std::vector<std::string> TaskTypes(const SimSetup& setup) {
  std::vector<std::string> types;
  for (const auto& t : setup.tasks()) {
    const std::string type = ToString(t->type);
    if (std::find(types.begin(), types.end(), type) == types.end()) types.push_back(type);
  }
  return types;
}

// A method that shares WHIRL's iteration 0 starts from a copy of it, unless a record of its own
// is there already (a resumed study).
void SeedWithIteration0(const std::vector<learner::SampleRecord>& whirl_record,
                        const fs::path& experiment) {
  if (whirl_record.empty() || fs::exists(experiment / "record.jsonl")) return;
  learner::ExperimentStore store = learner::ExperimentStore::Create(experiment);
  for (const learner::SampleRecord& s : whirl_record) {
    if (s.iteration == 0) store.Append(s);
  }
}

// One method's record counted into the seed's result, and its line for a person.
std::string AddCounts(const std::vector<learner::SampleRecord>& record, const SimSetup& setup,
                      const StudyMethod& m, int iterations, const std::string& type,
                      StudySeedResult& r) {
  const RecordCounts counts = CountRecord(record, iterations);
  TypeCounts mine;
  AddByType(counts, setup, iterations, &mine);
  r.by_method[m.name][type] = mine[type];
  for (const auto& [task, per] : counts) r.instances[m.name][task] = per;
  for (const auto& t : setup.tasks()) {
    if (ToString(t->type) != type) continue;
    const auto it = counts.find(t->name);
    const Counts last = it == counts.end() || it->second.empty() ? Counts{} : it->second.back();
    r.runs[m.name][type][ToString(t->split)].push_back({last.success, last.executed});
  }
  std::string line = "  seed " + std::to_string(r.seed) + ", " + type + ", " + m.name + ":";
  for (const auto& [split, per] : mine[type]) {
    line += "  " + split + " ";
    for (std::size_t it = 0; it < per.size(); ++it) line += (it ? " / " : "") + Percent(Rate(per[it]));
  }
  return line;
}

}  // namespace

StudySeedResult RunStudySeed(std::uint64_t seed, const std::vector<fs::path>& task_files,
                             const std::vector<StudyMethod>& methods, const learner::VideoEncoder& encoder,
                             const fs::path& dir,
                             int calibration_poses, bool session_gap, const StudySeedCallbacks& callbacks) {
  return RunStudySeedIn(seed, task_files, methods, encoder, dir, dir / "calibration", calibration_poses,
                        session_gap, callbacks);
}

StudySeedResult RunStudySeedIn(std::uint64_t seed, const std::vector<fs::path>& task_files,
                               const std::vector<StudyMethod>& methods, const learner::VideoEncoder& encoder,
                               const fs::path& dir, const fs::path& calibration_dir, int calibration_poses,
                               bool session_gap, const StudySeedCallbacks& callbacks) {
  const auto print = [&](const std::string& line) {
    if (callbacks.print) callbacks.print(line);
  };
  StudySeedResult r;
  r.seed = seed;
  SimSetupOptions so;
  so.calibration_poses = calibration_poses;
  so.calibration_seed = seed;
  so.demo_seed = seed + 1;
  so.gap.enabled = session_gap;
  const SimSetup setup(task_files, calibration_dir, so, [&](const std::string& line) {
    print("  seed " + std::to_string(seed) + ": " + line);
  });
  r.prior = setup.PriorSummary();
  if (callbacks.on_setup) callbacks.on_setup(setup);
  const bool has_whirl = std::any_of(methods.begin(), methods.end(),
                                     [](const StudyMethod& m) { return m.name == "WHIRL"; });
  // One policy per task type, trained on its training instances and evaluated on its test ones
  // (the paper's Table 1 trains a policy per task).
  const std::vector<std::string> types = TaskTypes(setup);
  for (std::size_t ti = 0; ti < types.size(); ++ti) {
    const std::string type = types[ti];
    const TaskFilter of_type = [type](const Task& t) { return type == ToString(t.type); };
    std::vector<learner::SampleRecord> whirl_record;
    for (const StudyMethod& m : methods) {
      learner::WhirlConfig config = m.config;
      config.seed = learner::DeriveSeed(seed, {static_cast<std::uint64_t>(ti)});
      const fs::path experiment = dir / MethodSlug(m.name) / type;
      if (m.shares_iteration0 && has_whirl) SeedWithIteration0(whirl_record, experiment);
      int last = 0;
      const std::vector<learner::SampleRecord> record = RunExperiment(
          config, encoder, setup, experiment,
          [&](int d, int) {
            if (callbacks.on_samples) callbacks.on_samples(d - last);
            last = d;
          },
          of_type);
      if (m.name == "WHIRL") whirl_record = record;
      print(AddCounts(record, setup, m, config.iterations, type, r));
    }
  }
  return r;
}

Json StudyResults(const std::vector<StudySeedResult>& seeds, const std::vector<StudyMethod>& methods,
                  const learner::WhirlConfig& base, const std::string& command) {
  Json json;
  json["about"]["command"] = command;
  json["about"]["note"] = std::string(kResultsNote) + ", pooled over seeds and instances";
  for (const StudySeedResult& r : seeds) json["about"]["seeds"].push_back(r.seed);
  json["about"]["iterations"] = base.iterations;
  json["about"]["samples"] = base.samples;
  json["about"]["test_samples"] = base.test_samples;
  json["about"]["encoder"] = learner::EncoderJson(base.encoder);
  for (const StudyMethod& m : methods) {
    TypeCounts pooled;
    for (const StudySeedResult& r : seeds) {
      for (const auto& [type, splits] : r.by_method.at(m.name)) {
        for (const auto& [split, per] : splits) {
          std::vector<Counts>& sum = pooled[type][split];
          sum.resize(per.size());
          for (std::size_t it = 0; it < per.size(); ++it) sum[it] += per[it];
        }
      }
    }
    json[m.name] = RatesJson(pooled);
    for (const StudySeedResult& r : seeds) {
      const std::string seed = std::to_string(r.seed);
      json["about"]["per_seed"][seed][m.name] = RatesJson(r.by_method.at(m.name));
      for (const auto& [task, per] : r.instances.at(m.name)) {
        Json rates = Json::array();
        for (const Counts& c : per) rates.push_back(Rate(c));
        json["about"]["per_seed"][seed]["instances"][m.name][task] = rates;
      }
      json["about"]["per_seed"][seed]["prior"] = r.prior;
    }
  }
  return json;
}

namespace {

// Every seed's instance-runs of a method, type and split, in seed order.
std::vector<learner::RunCount> RunsOf(const std::vector<StudySeedResult>& seeds,
                                      const std::string& method, const std::string& type,
                                      const std::string& split) {
  std::vector<learner::RunCount> all;
  for (const StudySeedResult& r : seeds) {
    const auto m = r.runs.find(method);
    if (m == r.runs.end() || !m->second.count(type) || !m->second.at(type).count(split)) continue;
    const auto& v = m->second.at(type).at(split);
    all.insert(all.end(), v.begin(), v.end());
  }
  return all;
}

Json IntervalJson(const learner::RateInterval& i, std::size_t runs) {
  return Json{{"estimate", i.estimate}, {"lower", i.lower}, {"upper", i.upper}, {"instance_runs", runs}};
}

std::string PercentRange(const learner::RateInterval& i, bool sign) {
  auto p = [sign](double v) {
    const long r = std::lround(100 * v);
    std::string text = std::to_string(r);
    if (sign && r > 0) text.insert(text.begin(), '+');
    return text;
  };
  return p(i.estimate) + " (" + p(i.lower) + " … " + p(i.upper) + ")";
}

}  // namespace

StudyTables AddStudyIntervals(Json& json, const std::vector<StudySeedResult>& seeds,
                              const std::vector<StudyMethod>& methods, int resamples) {
  constexpr double kLevel = 0.95;
  const bool has_whirl = std::any_of(methods.begin(), methods.end(),
                                     [](const StudyMethod& m) { return m.name == "WHIRL"; });
  StudyTables tables;
  for (const auto& [type, splits] : json[methods.front().name].items()) {
    for (const std::string split : {"train", "test"}) {
      if (splits.contains(split)) tables.cells.push_back({type, split});
    }
  }
  json["about"]["intervals_note"] =
      "95 % percentile intervals of the last iteration's pooled rate, from " +
      std::to_string(resamples) +
      " resamples of the instance-runs (seed x instance), not of the samples; differences paired "
      "on the same runs";
  for (const StudyMethod& m : methods) {
    for (const StudyCell& c : tables.cells) {
      const Json& rates = json[m.name][c.type][c.split];
      tables.rates[m.name][c.key()] = Percent(rates.back()) + " (" + Percent(rates.front()) + ")";
      const std::vector<learner::RunCount> all = RunsOf(seeds, m.name, c.type, c.split);
      std::vector<learner::RunCount> runs = all;
      std::erase_if(runs, [](const learner::RunCount& x) { return x.executed == 0; });
      if (runs.empty()) continue;
      const learner::RateInterval i = learner::PooledRateInterval(runs, kLevel, resamples, 0);
      json["about"]["intervals"][m.name][c.type][c.split] = IntervalJson(i, runs.size());
      tables.intervals[m.name][c.key()] = PercentRange(i, false);
      if (m.name == "WHIRL" || !has_whirl) continue;
      // Pairs in which both executed something (a run can be all screened out).
      const std::vector<learner::RunCount> wa = RunsOf(seeds, "WHIRL", c.type, c.split), &wb = all;
      if (wa.size() != wb.size()) continue;
      std::vector<learner::RunCount> a, b;
      for (std::size_t k = 0; k < wa.size(); ++k) {
        if (wa[k].executed > 0 && wb[k].executed > 0) {
          a.push_back(wa[k]);
          b.push_back(wb[k]);
        }
      }
      if (a.empty()) continue;
      const learner::RateInterval d = learner::PairedDifferenceInterval(a, b, kLevel, resamples, 0);
      json["about"]["differences"]["WHIRL - " + m.name][c.type][c.split] = IntervalJson(d, a.size());
      tables.differences[m.name][c.key()] = PercentRange(d, true);
    }
  }
  return tables;
}

namespace {

// A row per method that `table` has ("—" where it lacks a cell), labelled `prefix` + the name.
void CellTable(std::ostringstream& md, const StudyCellTable& table, const std::string& prefix,
               const std::vector<StudyMethod>& methods, const std::vector<StudyCell>& cells) {
  md << "| method |";
  for (const StudyCell& c : cells) md << " " << c.type << " (" << c.split << ") |";
  md << "\n|---|";
  for (std::size_t i = 0; i < cells.size(); ++i) md << "---|";
  md << "\n";
  for (const StudyMethod& m : methods) {
    const auto row = table.find(m.name);
    if (row == table.end()) continue;
    md << "| " << prefix << m.name << " |";
    for (const StudyCell& c : cells) {
      const auto v = row->second.find(c.key());
      md << " " << (v == row->second.end() ? std::string("—") : v->second) << " |";
    }
    md << "\n";
  }
}

}  // namespace

std::string StudySummaryMarkdown(const std::string& command, int seconds, int iterations,
                                 const std::vector<StudyMethod>& methods, const StudyTables& tables,
                                 int resamples, const std::string& time_note) {
  std::ostringstream md;
  md << "# whirl study\n\n`" << command << "`, " << seconds << " s"
     << (time_note.empty() ? "" : " " + time_note)
     << ". Success at each method's last iteration (WHIRL and its ablations: iteration "
     << iterations - 1 << "; BC: its one fit), pooled over seeds and instances; iteration 0 "
     << "in brackets.\n\n";
  CellTable(md, tables.rates, "", methods, tables.cells);
  md << "\nHow sure (learner/evaluation.h): the last iteration's rate in percent and its 95 % "
        "interval, from "
     << resamples << " resamples of the instance-runs (seed × instance), not of the samples, "
     << "since a run's samples share its prior.\n\n";
  CellTable(md, tables.intervals, "", methods, tables.cells);
  if (!tables.differences.empty()) {
    md << "\nWHIRL minus each method, in points, paired on the same instance-runs (95 % "
          "interval):\n\n";
    CellTable(md, tables.differences, "WHIRL − ", methods, tables.cells);
  }
  md << "\n![learning curves](learning_curves.png)\n";
  return md.str();
}

}  // namespace whirl::sim
