// The prior study's summary on trials made by hand: the groups, the counts, the medians and the
// outcomes, summary.json and summary.md, and trials.csv's lines. Trials themselves:
// prior_trial_test.cc; the command end to end: tests/cli/sim_cli_test.sh.

#include "whirl/sim/prior_study.h"

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace whirl::sim {
namespace {

Task MakeTask(const std::string& name, TaskType type, TaskSplit split) {
  Task t;
  t.name = name;
  t.type = type;
  t.split = split;
  return t;
}

PriorTrial Trial(const std::string& task, bool prior_ok, bool executed, bool success, double error_m) {
  PriorTrial r;
  r.task = task;
  r.prior_ok = prior_ok;
  r.prior_error = prior_ok ? "" : "no contact segment: \"flicker\"";
  r.error_interaction_m = r.error_mid_m = r.error_end_m = error_m;
  r.executed = executed;
  r.verdict.reason = executed ? "ok" : "scene_collision";
  r.success = success;
  r.outcome.grasped = success;
  return r;
}

TEST(PriorStudy, JobsAreEveryTaskWithEverySeed) {
  const std::vector<PriorStudyJob> jobs = PriorStudyJobs(2, 3, 5);
  ASSERT_EQ(jobs.size(), 6u);
  EXPECT_EQ(jobs[0].task, 0);
  EXPECT_EQ(jobs[0].seed, 5u);
  EXPECT_EQ(jobs[5].task, 1);
  EXPECT_EQ(jobs[5].seed, 7u);
}

TEST(PriorStudy, SummaryCountsEachTrialInItsTypeAndItsTypeAndSplit) {
  const std::vector<Task> tasks = {MakeTask("drawer_a", TaskType::kDrawer, TaskSplit::kTrain),
                                   MakeTask("drawer_d", TaskType::kDrawer, TaskSplit::kTest)};
  const std::vector<PriorStudyJob> jobs = PriorStudyJobs(2, 2, 1);
  const std::vector<PriorTrial> trials = {Trial("drawer_a", true, true, true, 0.01),
                                          Trial("drawer_a", false, false, false, NAN),
                                          Trial("drawer_d", true, false, false, 0.03),
                                          Trial("drawer_d", true, true, false, 0.02)};
  const auto groups = SummarisePriorStudy(tasks, jobs, trials);
  ASSERT_EQ(groups.size(), 3u);  // drawer, drawer/test, drawer/train
  const PriorStudyGroup& all = groups.at("drawer");
  EXPECT_EQ(all.trials, 4);
  EXPECT_EQ(all.priors, 3);
  EXPECT_EQ(all.screened_out, 1);
  EXPECT_EQ(all.executed, 2);
  EXPECT_EQ(all.successes, 1);
  EXPECT_DOUBLE_EQ(all.success_rate(), 0.25);
  EXPECT_EQ(all.e_all.size(), 9u);
  EXPECT_EQ(all.reasons.at("no prior"), 1);
  EXPECT_EQ(all.reasons.at("scene_collision"), 1);
  EXPECT_EQ(all.reasons.at("success"), 1);
  EXPECT_EQ(all.reasons.at("closed without a grasp"), 1);
  EXPECT_EQ(groups.at("drawer/train").trials, 2);
  EXPECT_EQ(groups.at("drawer/test").successes, 0);

  const nlohmann::json j = PriorStudySummaryJson(groups);
  EXPECT_DOUBLE_EQ(j["drawer"]["median_error_all_m"].get<double>(), 0.02);
  EXPECT_DOUBLE_EQ(j["drawer/test"]["median_error_interaction_m"].get<double>(), 0.025);
  EXPECT_EQ(j["drawer"]["outcomes"]["success"], 1);
  const std::string md = PriorStudySummaryMarkdown(groups);
  EXPECT_NE(md.find("| drawer | 4 | 3 | 2.0 / 2.0 / 2.0 / 2.0 | 3.0 | 1 | 1 | 25 % |"), std::string::npos) << md;
}

TEST(PriorStudy, ACsvLineHasEveryColumnAndNoBareQuotes) {
  const Task task = MakeTask("drawer_a", TaskType::kDrawer, TaskSplit::kTrain);
  const std::string line = PriorTrialCsvLine(Trial("drawer_a", false, false, false, NAN), task);
  const std::string header = PriorTrialCsvHeader();
  EXPECT_EQ(std::count(line.begin(), line.end(), ','), std::count(header.begin(), header.end(), ','));
  EXPECT_NE(line.find("\"no contact segment: 'flicker'\""), std::string::npos) << line;
  EXPECT_EQ(line.substr(0, 21), "drawer_a,drawer,train");
  EXPECT_EQ(line.back(), '\n');
}

}  // namespace
}  // namespace whirl::sim
