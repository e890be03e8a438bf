// `whirl sim prior-study`: the human prior on simulated demonstrations (issue 4's acceptance):
// per task and seed, a demonstration → the prior → its waypoints against the truth → Ψ screened
// and executed in the simulated kitchen. Trials run on all cores; each is appended to trials.csv
// as it finishes, so an interrupted study keeps what it measured.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "plot.h"
#include "progress.h"
#include "whirl/common/statistics.h"
#include "whirl/sim/prior_trial.h"
#include "whirl/sim/task.h"
#include "whirl/twin/config.h"

namespace whirl::apps {
namespace {

namespace fs = std::filesystem;

std::string CsvLine(const sim::PriorTrial& r, const sim::Task& task) {
  std::ostringstream s;
  s.precision(5);
  s << r.task << ',' << sim::ToString(task.type) << ',' << sim::ToString(task.split) << ',' << r.seed << ','
    << (r.prior_ok ? 1 : 0) << ',' << r.error_interaction_m << ',' << r.error_mid_m << ',' << r.error_end_m << ','
    << r.frame_error_interaction << ',' << r.frame_error_end << ',' << r.closing_to_bar_rad * 180.0 / M_PI << ','
    << r.prior.psi.v[12] << ',' << r.prior.orientation_from << ',' << r.prior.psi.v[9] * 180.0 / M_PI << ','
    << r.prior.reach.joint << ',' << r.prior.reach.kept_arc_fraction << ','
    << r.verdict.reason << ',' << (r.executed ? 1 : 0) << ','
    << (r.outcome.grasped ? 1 : 0) << ',' << sim::ToString(r.outcome.grasp_end) << ','
    << r.outcome.object_displacement << ',' << (r.success ? 1 : 0) << ",\"";
  std::string why = !r.prior_ok       ? r.prior_error
                    : !r.executed       ? "step " + std::to_string(r.verdict.step) + ": " + r.verdict.detail
                    : r.outcome.stopped ? "stopped: " + r.outcome.stop_reason
                                        : r.outcome.grasp_miss;
  std::replace(why.begin(), why.end(), '"', '\'');
  s << why << "\"\n";
  return s.str();
}

struct TypeSummary {
  int trials = 0, priors = 0, screened_out = 0, executed = 0, grasped = 0, successes = 0;
  std::vector<double> e_int, e_mid, e_end, e_all;
  std::map<std::string, int> reasons;
};

}  // namespace

void AddSimPriorStudyCommand(CLI::App& sim, int* exit_code) {
  CLI::App* cmd = sim.add_subcommand(
      "prior-study", "The human prior on simulated demonstrations: waypoint errors against the truth, and success when executed");
  auto tasks_dir = std::make_shared<std::string>(std::string(WHIRL_ASSETS_DIR) + "/tasks");
  auto split = std::make_shared<std::string>("all");
  auto seeds = std::make_shared<int>(7);
  auto first_seed = std::make_shared<std::uint64_t>(1);
  auto out = std::make_shared<std::string>();
  auto threads = std::make_shared<int>(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  auto config = std::make_shared<std::string>();
  auto no_screen = std::make_shared<bool>(false);
  auto robot_file = std::make_shared<std::string>();
  cmd->add_option("--tasks", *tasks_dir, "Folder of task YAMLs")->capture_default_str()->check(CLI::ExistingDirectory);
  cmd->add_option("--split", *split, "train, test or all")->capture_default_str()->check(CLI::IsMember({"train", "test", "all"}));
  cmd->add_option("--seeds", *seeds, "Demonstrations per task (seeds first-seed, first-seed + 1, ...)")->capture_default_str();
  cmd->add_option("--first-seed", *first_seed, "First seed")
      ->check(kSeedValidator)->capture_default_str();
  cmd->add_option("--threads", *threads, "Trials in parallel")->capture_default_str();
  cmd->add_option("--config", *config, "Scene, trajectory and screen options (assets/config/screen.yaml)")->check(CLI::ExistingFile);
  cmd->add_flag("--no-screen", *no_screen, "Execute every prior, also those the screen rejects");
  auto exact = std::make_shared<bool>(false);
  cmd->add_flag("--exact", *exact,
                "The robot follows the commanded joints exactly (no execution error; docs/simulated-kitchen.md)");
  cmd->add_option("--robot", *robot_file,
                  "Robot URDF for every trial instead of the tasks' `robot` (e.g. a gripper variant)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", *out, "Folder for trials.csv, summary.json, summary.md and PNGs")->required();
  cmd->callback([=] {
    if (*seeds < 1) throw std::invalid_argument("--seeds must be >= 1");
    if (*threads < 1) throw std::invalid_argument("--threads must be >= 1");
    const std::vector<sim::Task> tasks =
        sim::LoadTasks(*tasks_dir, *split == "all" ? std::nullopt : std::optional<std::string>(*split));
    // One robot for the whole study: the tasks' own (they must agree) or --robot.
    if (robot_file->empty()) {
      for (const sim::Task& t : tasks) sim::RequireSameRobot(tasks.front(), t, "choose it with --robot");
    }
    const twin::RobotModel robot =
        twin::RobotModel::LoadUrdf(robot_file->empty() ? tasks.front().robot_urdf : fs::path(*robot_file));
    const twin::StretchIk ik(robot);
    sim::PriorTrialOptions options;
    if (!config->empty()) options.dry_run = twin::LoadDryRunConfigYaml(*config);
    options.screen = !*no_screen;
    options.execution.enabled = !*exact;

    const fs::path dir(*out);
    fs::create_directories(dir);
    std::ofstream csv(dir / "trials.csv");
    if (!csv) throw std::runtime_error((dir / "trials.csv").string() + ": cannot be written");
    csv << "task,type,split,seed,prior_ok,error_interaction_m,error_mid_m,error_end_m,frame_error_interaction,"
           "frame_error_end,closing_to_bar_deg,gripper,orientation_from,yaw_deg,reach_limited_by,reach_kept_arc_fraction,screen,executed,"
           "grasped,grasp_end,object_displacement,success,"
           "note\n";
    csv.flush();

    struct Job {
      int task;
      std::uint64_t seed;
    };
    std::vector<Job> jobs;
    for (int t = 0; t < static_cast<int>(tasks.size()); ++t) {
      for (int s = 0; s < *seeds; ++s) jobs.push_back({t, *first_seed + static_cast<std::uint64_t>(s)});
    }
    std::vector<sim::PriorTrial> results(jobs.size());
    std::atomic<std::size_t> next{0};
    std::mutex mutex;
    int done = 0;
    Progress progress("prior trials", static_cast<int>(jobs.size()));
    std::string failure;
    auto worker = [&] {
      for (std::size_t i = next++; i < jobs.size(); i = next++) {
        const sim::Task& task = tasks[jobs[i].task];
        try {
          sim::PriorTrial r = sim::RunPriorTrial(task, robot, ik, jobs[i].seed, options);
          std::lock_guard<std::mutex> lock(mutex);
          csv << CsvLine(r, task);
          csv.flush();
          results[i] = std::move(r);
          progress.Update(++done);
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mutex);
          if (failure.empty()) failure = task.name + " seed " + std::to_string(jobs[i].seed) + ": " + e.what();
          next = jobs.size();
        }
      }
    };
    std::vector<std::thread> pool;
    for (int k = 0; k < std::min<int>(*threads, static_cast<int>(jobs.size())); ++k) pool.emplace_back(worker);
    for (std::thread& th : pool) th.join();
    if (!failure.empty()) throw std::runtime_error("prior-study stopped: " + failure);

    // Per task type (and split), then the whole.
    std::map<std::string, TypeSummary> by_group;
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      const sim::Task& task = tasks[jobs[i].task];
      const sim::PriorTrial& r = results[i];
      for (const std::string& key : {std::string(sim::ToString(task.type)),
                                     std::string(sim::ToString(task.type)) + "/" + sim::ToString(task.split)}) {
        TypeSummary& g = by_group[key];
        ++g.trials;
        if (!r.prior_ok) {
          ++g.reasons["no prior"];
          continue;
        }
        ++g.priors;
        g.e_int.push_back(r.error_interaction_m);
        g.e_mid.push_back(r.error_mid_m);
        g.e_end.push_back(r.error_end_m);
        for (double e : {r.error_interaction_m, r.error_mid_m, r.error_end_m}) g.e_all.push_back(e);
        if (!r.executed) {
          ++g.screened_out;
          ++g.reasons[r.verdict.reason];
          continue;
        }
        ++g.executed;
        g.grasped += r.outcome.grasped ? 1 : 0;
        g.successes += r.success ? 1 : 0;
        ++g.reasons[r.success            ? std::string("success")
                    : r.outcome.grasped  ? std::string("grasp ") + sim::ToString(r.outcome.grasp_end)
                    : r.outcome.stopped  ? std::string("robot stopped before the grasp")
                                         : std::string("closed without a grasp")];
      }
    }
    nlohmann::json summary;
    std::ostringstream md;
    md << "| tasks | trials | priors | median error w_int / w_mid / w_end / all (cm) | 90th pct all (cm) | screened out | "
          "grasped | success rate |\n|---|---|---|---|---|---|---|---|\n";
    std::printf("%-18s %6s %6s  %-28s %8s %8s %8s %8s\n", "tasks", "trials", "priors", "median err int/mid/end/all cm",
                "p90 cm", "screened", "grasped", "success");
    for (const auto& [key, g] : by_group) {
      const double rate = g.trials ? static_cast<double>(g.successes) / g.trials : 0.0;
      nlohmann::json j = {{"trials", g.trials},
                          {"priors", g.priors},
                          {"median_error_interaction_m", Median(g.e_int)},
                          {"median_error_mid_m", Median(g.e_mid)},
                          {"median_error_end_m", Median(g.e_end)},
                          {"median_error_all_m", Median(g.e_all)},
                          {"p90_error_all_m", Percentile(g.e_all, 0.9)},
                          {"screened_out", g.screened_out},
                          {"executed", g.executed},
                          {"grasped", g.grasped},
                          {"successes", g.successes},
                          {"success_rate", rate},
                          {"outcomes", g.reasons}};
      summary[key] = j;
      char line[256];
      std::snprintf(line, sizeof(line), "%.1f / %.1f / %.1f / %.1f", 100 * Median(g.e_int), 100 * Median(g.e_mid),
                    100 * Median(g.e_end), 100 * Median(g.e_all));
      std::printf("%-18s %6d %6d  %-28s %8.1f %8d %8d %7.0f%%\n", key.c_str(), g.trials, g.priors, line,
                  100 * Percentile(g.e_all, 0.9), g.screened_out, g.grasped, 100 * rate);
      md << "| " << key << " | " << g.trials << " | " << g.priors << " | " << line << " | ";
      char p90[32];
      std::snprintf(p90, sizeof(p90), "%.1f", 100 * Percentile(g.e_all, 0.9));
      md << p90 << " | " << g.screened_out << " | " << g.grasped << " | " << static_cast<int>(std::lround(100 * rate))
         << " % |\n";
    }
    std::ofstream(dir / "summary.json") << summary.dump(2) << "\n";
    std::ofstream(dir / "summary.md") << md.str();

    // Picture: median waypoint errors and success rates per task type.
    cv::Mat canvas(420, 1000, CV_8UC3, cv::Scalar(255, 255, 255));
    Chart errors, success;
    errors.title = "median waypoint error (cm)";
    errors.x_label = "drawer | door | dishwasher";
    errors.y_label = "cm";
    success.title = "prior success rate (screened, executed)";
    success.x_label = "drawer | door | dishwasher";
    success.y_label = "rate";
    const char* types[] = {"drawer", "door", "dishwasher"};
    const cv::Scalar colours[] = {{200, 80, 30}, {40, 160, 40}, {40, 40, 220}};
    const char* names[] = {"w_interaction", "w_mid", "w_end"};
    double y_max = 3.5;
    for (int w = 0; w < 3; ++w) {
      Series s{{}, {}, colours[w], names[w], Series::Kind::kBars};
      for (int k = 0; k < 3; ++k) {
        if (!by_group.count(types[k])) continue;
        const TypeSummary& g = by_group[types[k]];
        const double e = 100 * Median(w == 0 ? g.e_int : w == 1 ? g.e_mid : g.e_end);
        s.x.push_back(k + 0.25 * (w - 1));
        s.y.push_back(std::isfinite(e) ? e : 0.0);
        y_max = std::max(y_max, 1.1 * s.y.back());
      }
      errors.series.push_back(s);
    }
    errors.x_min = -0.6, errors.x_max = 2.6, errors.y_min = 0, errors.y_max = y_max;
    errors.rules.push_back({3.0, cv::Scalar(0, 0, 0), "3 cm target"});
    Series rate{{}, {}, colours[0], "success", Series::Kind::kBars};
    for (int k = 0; k < 3; ++k) {
      if (!by_group.count(types[k])) continue;
      const TypeSummary& g = by_group[types[k]];
      rate.x.push_back(k);
      rate.y.push_back(g.trials ? static_cast<double>(g.successes) / g.trials : 0.0);
    }
    success.series.push_back(rate);
    success.x_min = -0.6, success.x_max = 2.6, success.y_min = 0, success.y_max = 1;
    success.rules.push_back({0.3, cv::Scalar(120, 120, 120), "30 %"});
    success.rules.push_back({0.5, cv::Scalar(120, 120, 120), "50 %"});
    errors.Draw(canvas, cv::Rect(0, 0, 500, 420));
    success.Draw(canvas, cv::Rect(500, 0, 500, 420));
    WritePng((dir / "prior_study.png").string(), canvas);
    std::printf("wrote trials.csv, summary.json, summary.md and prior_study.png to %s\n", out->c_str());
    *exit_code = 0;
  });
}

}  // namespace whirl::apps
