// The study's logic on counts made by hand: the method table, pooling over seeds (every executed
// sample weighs the same), the intervals and the paired differences, and summary.md. The study
// end to end (setups, experiments, resuming) is tests/cli/train_study_cli_test.sh.

#include "whirl/sim/study.h"

#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace whirl::sim {
namespace {

TEST(StudyMethods, AreWhirlItsAblationsAndBehaviourCloning) {
  learner::WhirlConfig base;
  base.iterations = 3;
  base.explore_probability = 0.3;
  const std::vector<StudyMethod> m =
      StudyMethods(base, {"WHIRL", "no exploration", "no agent-agnostic", "BC"});
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0].config.explore_probability, 0.3);
  EXPECT_FALSE(m[0].shares_iteration0);
  EXPECT_EQ(m[1].config.explore_probability, 0.0);
  EXPECT_TRUE(m[1].shares_iteration0);
  EXPECT_FALSE(m[2].config.agent_agnostic);
  EXPECT_FALSE(m[2].shares_iteration0);  // its iteration 0 compares raw videos: not WHIRL's
  EXPECT_TRUE(m[3].config.behaviour_cloning);
  EXPECT_EQ(m[3].config.iterations, 2);
  base.iterations = 1;
  EXPECT_EQ(StudyMethods(base, {"BC"})[0].config.iterations, 1);
}

TEST(StudyMethods, AnUnknownMethodIsNamed) {
  try {
    StudyMethods({}, {"WHIRL", "dagger"});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown method 'dagger'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(MethodSlug("no agent-agnostic"), "no_agent_agnostic");
  EXPECT_EQ(MethodSlug("WHIRL"), "whirl");
}

// A seed with one drawer type: `whirl` and `bc` are the (successes, executed) of each training
// instance-run at the last of two iterations; iteration 0 has 10 executed, 1 success per run.
StudySeedResult Seed(std::uint64_t seed, const std::vector<learner::RunCount>& whirl,
                     const std::vector<learner::RunCount>& bc) {
  StudySeedResult r;
  r.seed = seed;
  r.prior = Json::object();
  for (const auto& [name, runs] : {std::pair{"WHIRL", whirl}, std::pair{"BC", bc}}) {
    std::vector<Counts>& pooled = r.by_method[name]["drawer"]["train"];
    pooled.resize(2);
    for (std::size_t k = 0; k < runs.size(); ++k) {
      Counts it0{10, 1, {}}, it1{runs[k].executed, runs[k].successes, {}};
      pooled[0] += it0;
      pooled[1] += it1;
      r.instances[name]["drawer_" + std::to_string(k)] = {it0, it1};
      r.runs[name]["drawer"]["train"].push_back(runs[k]);
    }
  }
  return r;
}

std::vector<StudyMethod> WhirlAndBc() { return StudyMethods({}, {"WHIRL", "BC"}); }

TEST(StudyResults, PoolSamplesNotRates) {
  // Seed 0: 5 of 10; seed 1: 3 of 30. Pooled 8 / 40 = 0.2 (the mean of the rates would be 0.3).
  const std::vector<StudySeedResult> seeds = {Seed(0, {{5, 10}}, {{1, 10}}),
                                              Seed(1, {{3, 30}}, {{1, 30}})};
  const Json j = StudyResults(seeds, WhirlAndBc(), {}, "whirl study --seeds 2");
  EXPECT_DOUBLE_EQ(j["WHIRL"]["drawer"]["train"][1].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(j["WHIRL"]["drawer"]["train"][0].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(j["about"]["per_seed"]["1"]["WHIRL"]["drawer"]["train"][1].get<double>(), 0.1);
  EXPECT_EQ(j["about"]["seeds"].size(), 2u);
  EXPECT_EQ(j["about"]["command"], "whirl study --seeds 2");
}

TEST(StudyIntervals, LeaveOutRunsThatExecutedNothingAndPairOnlyWhereBothExecuted) {
  // WHIRL: runs (5/10), (0/0), (3/10); BC: (2/10), (4/10), (0/0). WHIRL's column has 2 runs, BC's
  // 2, and the pairs in which both executed are only the first.
  const std::vector<StudySeedResult> seeds = {Seed(0, {{5, 10}, {0, 0}, {3, 10}}, {{2, 10}, {4, 10}, {0, 0}})};
  Json j = StudyResults(seeds, WhirlAndBc(), {}, "c");
  const StudyTables t = AddStudyIntervals(j, seeds, WhirlAndBc(), 200);
  ASSERT_EQ(t.cells.size(), 1u);
  EXPECT_EQ(t.cells[0].key(), "drawer/train");
  const Json& w = j["about"]["intervals"]["WHIRL"]["drawer"]["train"];
  EXPECT_EQ(w["instance_runs"], 2);
  EXPECT_DOUBLE_EQ(w["estimate"].get<double>(), 8.0 / 20.0);
  EXPECT_LE(w["lower"].get<double>(), w["estimate"].get<double>());
  EXPECT_GE(w["upper"].get<double>(), w["estimate"].get<double>());
  const Json& d = j["about"]["differences"]["WHIRL - BC"]["drawer"]["train"];
  EXPECT_EQ(d["instance_runs"], 1);
  EXPECT_DOUBLE_EQ(d["estimate"].get<double>(), 0.5 - 0.2);
  EXPECT_EQ(t.rates.at("WHIRL").at("drawer/train"), "40 % (10 %)");
  EXPECT_EQ(t.differences.at("BC").at("drawer/train").substr(0, 3), "+30");
  EXPECT_EQ(t.intervals.count("WHIRL"), 1u);
}

TEST(StudySummary, HasARowPerMethodAndTheDifferencesOnlyWhenThereAreAny) {
  const std::vector<StudySeedResult> seeds = {Seed(0, {{5, 10}}, {{2, 10}})};
  Json j = StudyResults(seeds, WhirlAndBc(), {}, "whirl study --seeds 1");
  const StudyTables t = AddStudyIntervals(j, seeds, WhirlAndBc(), 200);
  const std::string md = StudySummaryMarkdown("whirl study --seeds 1", 12, 2, WhirlAndBc(), t, 200);
  EXPECT_NE(md.find("`whirl study --seeds 1`, 12 s."), std::string::npos) << md;
  EXPECT_NE(md.find("| method | drawer (train) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| WHIRL | 50 % (10 %) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| BC | 20 % (10 %) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| WHIRL − BC | +30"), std::string::npos) << md;
  StudyTables no_differences = t;
  no_differences.differences.clear();
  EXPECT_EQ(StudySummaryMarkdown("c", 1, 2, WhirlAndBc(), no_differences, 200).find("WHIRL minus"),
            std::string::npos);
}

}  // namespace
}  // namespace whirl::sim
