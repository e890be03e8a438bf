// `whirl study`: WHIRL, its ablations and behaviour cloning (the paper's Table 1) in the simulated
// kitchen, over seeds, on train and test instances (docs/learner.md, "whirl study"; the figures
// are in docs/results.md). Per seed: every task calibrated from its own tag views, its prior
// extracted from its own demonstration; then each method trained in its own experiment folder.
// An interrupted study resumes: run the same command again.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "commands.h"
#include "plot.h"
#include "progress.h"
#include "whirl/common/file_io.h"
#include "whirl/learner/evaluation.h"
#include "whirl/learner/experiment_store.h"
#include "whirl/learner/whirl.h"
#include "whirl/sim/setup.h"
#include "whirl/sim/task.h"

namespace whirl::apps {
namespace {

namespace fs = std::filesystem;

struct StudyOptions {
  int seeds = 3;
  std::uint64_t first_seed = 0;
  std::string out;
  std::string config;
  std::string tasks_dir = std::string(WHIRL_ASSETS_DIR) + "/tasks";
  std::vector<std::string> tasks;  // names; empty: every task in tasks_dir
  std::vector<std::string> methods = {"WHIRL", "no exploration", "no agent-agnostic", "BC"};
  int threads = 2;
  bool quick = false;
};

struct Method {
  std::string name;
  learner::WhirlConfig config;
  /// Its iteration 0 is WHIRL's (the same draws and cost): copied from WHIRL's record and
  /// replayed, which checks that it is.
  bool shares_iteration0 = false;
};

std::vector<Method> Methods(const learner::WhirlConfig& base, const std::vector<std::string>& names) {
  std::vector<Method> out;
  for (const std::string& n : names) {
    Method m{n, base, false};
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

// A folder name for a method.
std::string Slug(const std::string& name) {
  std::string s;
  for (char c : name) s += (std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '_');
  return s;
}

std::string Percent(const Json& rate) {
  return rate.is_null() ? std::string("—")
                        : std::to_string(static_cast<int>(std::lround(100 * rate.get<double>()))) + " %";
}

void RunStudy(const StudyOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (options.seeds < 1) throw std::invalid_argument("--seeds must be >= 1");
  learner::WhirlConfig base =
      options.config.empty() ? learner::WhirlConfig{} : learner::LoadWhirlConfigYaml(options.config);
  if (options.quick) {
    base.iterations = 2;
    base.samples = 6;
    base.elites = 3;
    base.test_samples = 3;
    base.cvae.epochs = 50;
  }
  const std::vector<Method> methods = Methods(base, options.methods);
  bool has_whirl = false;
  for (const Method& m : methods) has_whirl |= m.name == "WHIRL";

  std::vector<fs::path> task_files;
  if (options.tasks.empty()) {
    for (const sim::Task& t : sim::LoadTasks(options.tasks_dir)) task_files.push_back(t.file);
  } else {
    for (const std::string& n : options.tasks) task_files.push_back(fs::path(options.tasks_dir) / (n + ".yaml"));
  }
  const fs::path out(options.out);
  fs::create_directories(out);

  std::mutex print_mutex;
  auto print = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(print_mutex);
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  print("whirl study: " + std::to_string(options.seeds) + " seeds, " + std::to_string(task_files.size()) +
        " tasks, methods: " + [&] {
          std::string s;
          for (const Method& m : methods) s += (s.empty() ? "" : ", ") + m.name;
          return s;
        }());

  // Per seed: the setup's counts by method.
  struct SeedResult {
    std::uint64_t seed = 0;
    std::map<std::string, sim::TypeCounts> by_method;
    std::map<std::string, sim::RecordCounts> instances;
    /// method -> type -> split -> the last iteration of each instance-run, in the setup's order.
    std::map<std::string, std::map<std::string, std::map<std::string, std::vector<learner::RunCount>>>> runs;
    Json prior;
    std::string error;
  };
  std::vector<SeedResult> results(options.seeds);
  std::atomic<int> next{0};
  std::mutex progress_mutex;
  std::unique_ptr<Progress> progress;
  std::atomic<int> done{0};
  int total = 0;
  std::once_flag total_once;

  auto run_seed = [&](int i) {
    SeedResult& r = results[i];
    r.seed = options.first_seed + i;
    const fs::path dir = out / ("seed_" + std::to_string(r.seed));
    sim::SimSetupOptions so;
    so.calibration_poses = options.quick ? 12 : 20;
    so.calibration_seed = r.seed;
    so.demo_seed = r.seed + 1;
    const sim::SimSetup setup(task_files, dir / "calibration", so, [&](const std::string& line) {
      print("  seed " + std::to_string(r.seed) + ": " + line);
    });
    r.prior = setup.PriorSummary();
    {
      std::lock_guard<std::mutex> lock(progress_mutex);
      std::call_once(total_once, [&] {
        // Replayed samples (WHIRL's iteration 0 in the methods that share it) count as done.
        for (const Method& m : methods) total += sim::SamplesPerRun(m.config, setup);
        total *= options.seeds;
        progress = std::make_unique<Progress>("samples", total);
      });
    }
    // One policy per task type, trained on its training instances and evaluated on its test ones
    // (the paper's Table 1 trains a policy per task). The type's learner seed is derived from the
    // seed and the type, so that the types' draws are independent.
    std::vector<std::string> types;
    for (const auto& t : setup.tasks()) {
      const std::string type = sim::ToString(t->type);
      if (std::find(types.begin(), types.end(), type) == types.end()) types.push_back(type);
    }
    for (std::size_t ti = 0; ti < types.size(); ++ti) {
      const std::string type = types[ti];
      const sim::TaskFilter of_type = [type](const sim::Task& t) {
        return type == sim::ToString(t.type);
      };
      std::vector<learner::SampleRecord> whirl_record;
      for (const Method& m : methods) {
        learner::WhirlConfig config = m.config;
        config.seed = learner::DeriveSeed(r.seed, {static_cast<std::uint64_t>(ti)});
        const fs::path experiment = dir / Slug(m.name) / type;
        // A method that shares WHIRL's iteration 0 starts from a copy of it, unless a record of
        // its own is there already (a resumed study).
        if (m.shares_iteration0 && has_whirl && !whirl_record.empty() &&
            !fs::exists(experiment / "record.jsonl")) {
          learner::ExperimentStore store = learner::ExperimentStore::Create(experiment);
          for (const learner::SampleRecord& s : whirl_record) {
            if (s.iteration == 0) store.Append(s);
          }
        }
        int last = 0;
        const std::vector<learner::SampleRecord> record = sim::RunExperiment(
            config, setup, experiment,
            [&](int d, int) {
              const int now = done.fetch_add(d - last) + (d - last);
              last = d;
              std::lock_guard<std::mutex> lock(progress_mutex);
              progress->Update(now);
            },
            of_type);
        if (m.name == "WHIRL") whirl_record = record;
        const sim::RecordCounts counts = sim::CountRecord(record, config.iterations);
        sim::TypeCounts mine;
        sim::AddByType(counts, setup, config.iterations, &mine);
        r.by_method[m.name][type] = mine[type];
        for (const auto& [task, per] : counts) r.instances[m.name][task] = per;
        for (const auto& t : setup.tasks()) {
          if (sim::ToString(t->type) != type) continue;
          const auto it = counts.find(t->name);
          const sim::Counts last = it == counts.end() || it->second.empty() ? sim::Counts{} : it->second.back();
          r.runs[m.name][type][sim::ToString(t->split)].push_back({last.success, last.executed});
        }
        std::string line = "  seed " + std::to_string(r.seed) + ", " + type + ", " + m.name + ":";
        for (const auto& [split, per] : mine[type]) {
          line += "  " + split + " ";
          for (std::size_t it = 0; it < per.size(); ++it)
            line += (it ? " / " : "") + Percent(sim::Rate(per[it]));
        }
        print(line);
      }
    }
  };
  std::vector<std::thread> pool;
  const int threads = std::max(1, std::min(options.threads, options.seeds));
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      for (int i = next++; i < options.seeds; i = next++) {
        try {
          run_seed(i);
        } catch (const std::exception& e) {
          results[i].error = e.what();
          print("seed " + std::to_string(options.first_seed + i) + " failed: " + e.what());
        }
      }
    });
  }
  for (std::thread& t : pool) t.join();
  for (const SeedResult& r : results) {
    if (!r.error.empty()) throw std::runtime_error("seed " + std::to_string(r.seed) + ": " + r.error);
  }

  // Pooled over seeds (every executed sample weighs the same).
  Json json;
  std::string command = "whirl study --seeds " + std::to_string(options.seeds) + " --first-seed " +
                        std::to_string(options.first_seed) + (options.quick ? " --quick" : "");
  json["about"]["command"] = command;
  json["about"]["note"] = std::string(sim::kResultsNote) + ", pooled over seeds and instances";
  for (const SeedResult& r : results) json["about"]["seeds"].push_back(r.seed);
  json["about"]["iterations"] = base.iterations;
  json["about"]["samples"] = base.samples;
  json["about"]["test_samples"] = base.test_samples;
  for (const Method& m : methods) {
    sim::TypeCounts pooled;
    for (const SeedResult& r : results) {
      for (const auto& [type, splits] : r.by_method.at(m.name)) {
        for (const auto& [split, per] : splits) {
          std::vector<sim::Counts>& sum = pooled[type][split];
          sum.resize(per.size());
          for (std::size_t it = 0; it < per.size(); ++it) sum[it] += per[it];
        }
      }
    }
    json[m.name] = sim::RatesJson(pooled);
    for (const SeedResult& r : results) {
      const std::string seed = std::to_string(r.seed);
      json["about"]["per_seed"][seed][m.name] = sim::RatesJson(r.by_method.at(m.name));
      for (const auto& [task, per] : r.instances.at(m.name)) {
        Json rates = Json::array();
        for (const sim::Counts& c : per) rates.push_back(sim::Rate(c));
        json["about"]["per_seed"][seed]["instances"][m.name][task] = rates;
      }
      json["about"]["per_seed"][seed]["prior"] = r.prior;
    }
  }
  // How sure: instance-runs (seed x instance) resampled, methods paired on the same runs
  // (learner/evaluation.h). Runs in which nothing executed are left out of a method's column.
  constexpr int kResamples = 2000;
  constexpr double kLevel = 0.95;
  auto runs_of = [&](const std::string& method, const std::string& type, const std::string& split) {
    std::vector<learner::RunCount> all;
    for (const SeedResult& r : results) {
      const auto m = r.runs.find(method);
      if (m == r.runs.end() || !m->second.count(type) || !m->second.at(type).count(split)) continue;
      const auto& v = m->second.at(type).at(split);
      all.insert(all.end(), v.begin(), v.end());
    }
    return all;
  };
  auto interval_json = [](const learner::RateInterval& i, std::size_t runs) {
    return Json{{"estimate", i.estimate}, {"lower", i.lower}, {"upper", i.upper}, {"instance_runs", runs}};
  };
  struct Cell {
    std::string type, split;
    std::string key() const { return type + "/" + split; }
  };
  std::vector<Cell> cells;
  for (const auto& [type, splits] : json[methods.front().name].items()) {
    for (const std::string split : {"train", "test"}) {
      if (splits.contains(split)) cells.push_back({type, split});
    }
  }
  json["about"]["intervals_note"] =
      "95 % percentile intervals of the last iteration's pooled rate, from 2000 resamples of the "
      "instance-runs (seed x instance), not of the samples; differences paired on the same runs";
  // method -> cell key -> text, for summary.md's tables.
  using CellTable = std::map<std::string, std::map<std::string, std::string>>;
  CellTable interval_cells, difference_cells;
  auto percent_range = [](const learner::RateInterval& i, bool sign) {
    auto p = [sign](double v) {
      const long r = std::lround(100 * v);
      return (sign && r > 0 ? "+" : "") + std::to_string(r);
    };
    return p(i.estimate) + " (" + p(i.lower) + " … " + p(i.upper) + ")";
  };
  for (const Method& m : methods) {
    for (const Cell& c : cells) {
      const std::vector<learner::RunCount> all = runs_of(m.name, c.type, c.split);
      std::vector<learner::RunCount> runs = all;
      std::erase_if(runs, [](const learner::RunCount& x) { return x.executed == 0; });
      if (runs.empty()) continue;
      const learner::RateInterval i = learner::PooledRateInterval(runs, kLevel, kResamples, 0);
      json["about"]["intervals"][m.name][c.type][c.split] = interval_json(i, runs.size());
      interval_cells[m.name][c.key()] = percent_range(i, false);
      if (m.name == "WHIRL" || !has_whirl) continue;
      // Pairs in which both executed something (a run can be all screened out).
      const std::vector<learner::RunCount> wa = runs_of("WHIRL", c.type, c.split), &wb = all;
      if (wa.size() != wb.size()) continue;
      std::vector<learner::RunCount> a, b;
      for (std::size_t k = 0; k < wa.size(); ++k) {
        if (wa[k].executed > 0 && wb[k].executed > 0) {
          a.push_back(wa[k]);
          b.push_back(wb[k]);
        }
      }
      if (a.empty()) continue;
      const learner::RateInterval d = learner::PairedDifferenceInterval(a, b, kLevel, kResamples, 0);
      json["about"]["differences"]["WHIRL - " + m.name][c.type][c.split] = interval_json(d, a.size());
      difference_cells[m.name][c.key()] = percent_range(d, true);
    }
  }
  WriteTextFileAtomically(out / "results.json", json.dump(2) + "\n");
  std::vector<std::string> names;
  for (const Method& m : methods) names.push_back(m.name);
  DrawLearningCurves(json, names, "whirl study: success per iteration, pooled over seeds", base.iterations,
                     out / "learning_curves.png");

  // The Table 1 shape: a row per method, the last iteration's rate per type and split.
  std::ostringstream md;
  md << "# whirl study\n\n`" << command << "`, " << static_cast<int>(std::chrono::duration<double>(
                                                      std::chrono::steady_clock::now() - start)
                                                      .count())
     << " s. Success at each method's last iteration (WHIRL and its ablations: iteration "
     << base.iterations - 1 << "; BC: its one fit), pooled over seeds and instances; iteration 0 "
     << "in brackets.\n\n";
  CellTable rate_cells;
  std::printf("\n%-18s", "method");
  for (const Cell& c : cells) std::printf(" %18s", c.key().c_str());
  std::printf("\n");
  for (const Method& m : methods) {
    std::printf("%-18s", m.name.c_str());
    for (const Cell& c : cells) {
      const Json& rates = json[m.name][c.type][c.split];
      const std::string cell = Percent(rates.back()) + " (" + Percent(rates.front()) + ")";
      rate_cells[m.name][c.key()] = cell;
      std::printf(" %18s", cell.c_str());
    }
    std::printf("\n");
  }
  // A row per method that `table` has ("—" where it lacks a cell), labelled `prefix` + the name.
  auto cell_table = [&](const CellTable& table, const std::string& prefix) {
    md << "| method |";
    for (const Cell& c : cells) md << " " << c.type << " (" << c.split << ") |";
    md << "\n|---|";
    for (std::size_t i = 0; i < cells.size(); ++i) md << "---|";
    md << "\n";
    for (const Method& m : methods) {
      const auto row = table.find(m.name);
      if (row == table.end()) continue;
      md << "| " << prefix << m.name << " |";
      for (const Cell& c : cells) {
        const auto v = row->second.find(c.key());
        md << " " << (v == row->second.end() ? std::string("—") : v->second) << " |";
      }
      md << "\n";
    }
  };
  cell_table(rate_cells, "");
  md << "\nHow sure (learner/evaluation.h): the last iteration's rate in percent and its 95 % interval, "
        "from "
     << kResamples << " resamples of the instance-runs (seed × instance), not of the samples, since a run's "
     << "samples share its prior.\n\n";
  cell_table(interval_cells, "");
  if (!difference_cells.empty()) {
    md << "\nWHIRL minus each method, in points, paired on the same instance-runs (95 % interval):\n\n";
    cell_table(difference_cells, "WHIRL − ");
  }
  md << "\n![learning curves](learning_curves.png)\n";
  WriteTextFileAtomically(out / "summary.md", md.str());
  std::printf("\nwrote results.json, summary.md, learning_curves.png and an experiment per seed and method to %s\n",
              out.string().c_str());
}

}  // namespace

void AddStudyCommand(CLI::App& app, int* exit_code) {
  CLI::App* cmd = app.add_subcommand(
      "study", "WHIRL, its ablations and BC (the paper's Table 1) over seeds, on train and test instances");
  auto o = std::make_shared<StudyOptions>();
  cmd->add_option("--seeds", o->seeds, "Seeds (demonstrations, calibration views, learner)")->capture_default_str();
  cmd->add_option("--first-seed", o->first_seed, "First seed")
      ->check(kSeedValidator)->capture_default_str();
  cmd->add_option("--out", o->out, "Output folder (an interrupted study there is resumed)")->required();
  cmd->add_option("--config", o->config, "WHIRL's parameters (YAML, as assets/config/whirl.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--tasks-dir", o->tasks_dir, "Folder of task YAMLs")->capture_default_str();
  cmd->add_option("--tasks", o->tasks, "Task names in --tasks-dir (default: all of them)")->delimiter(',');
  cmd->add_option("--methods", o->methods, "Methods, comma-separated")->delimiter(',')->capture_default_str();
  cmd->add_option("--threads", o->threads, "Seeds run in parallel")->capture_default_str();
  cmd->add_flag("--quick", o->quick, "2 iterations of 6 samples (3 per test task): a check, not a measurement");
  cmd->callback([=] {
    RunStudy(*o);
    *exit_code = 0;
  });
}

}  // namespace whirl::apps
