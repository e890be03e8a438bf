// A study's cells on counts made by hand: their numbering, cell.json written and merged back into
// the same seeds' results (and the same results.json), the merge refusing a missing cell, a cell
// of another study and two cells that disagree on a seed's prior. A cell run end to end, on
// Slurm, is tests/cli/study_slurm_cli_test.sh.

#include "whirl/sim/study_cells.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

namespace whirl::sim {
namespace {

namespace fs = std::filesystem;

// A seed with a drawer type: per method, two instance-runs over two iterations.
StudySeedResult HandSeed(std::uint64_t seed, const std::vector<std::string>& methods) {
  StudySeedResult r;
  r.seed = seed;
  r.prior = Json{{"drawer_a", {{"type", "drawer"}, {"success", seed % 2 == 0}}}};
  int k = 0;
  for (const std::string& m : methods) {
    for (const std::string split : {"train", "test"}) {
      Counts it0{10, 1 + k, {{"collision", 2}}}, it1{8, 3 + static_cast<int>(seed % 3), {}};
      r.by_method[m]["drawer"][split] = {it0, it1};
      r.instances[m]["drawer_" + split] = {it0, it1};
      r.runs[m]["drawer"][split] = {{it1.success, it1.executed}};
      ++k;
    }
  }
  return r;
}

class StudyCellsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    out_ = fs::temp_directory_path() / ("study_cells_test_" + std::to_string(::getpid()));
    fs::remove_all(out_);
    methods_ = StudyMethods({}, {"WHIRL", "BC"});
    cells_ = StudyCellIds(5, 2, methods_);
  }
  void TearDown() override { fs::remove_all(out_); }
  fs::path out_;
  std::vector<StudyMethod> methods_;
  std::vector<StudyCellId> cells_;
  const Json study_ = Json{{"seeds", 2}};
};

TEST_F(StudyCellsTest, AreNumberedSeedMajorAndNamed) {
  ASSERT_EQ(cells_.size(), 4u);
  EXPECT_EQ(cells_[1].seed, 5u);
  EXPECT_EQ(cells_[1].method, "BC");
  EXPECT_EQ(cells_[2].seed, 6u);
  EXPECT_EQ(cells_[2].method, "WHIRL");
  EXPECT_EQ(DescribeCell(cells_[3], 3), "cell 3 (seed 6, BC)");
  EXPECT_EQ(CellFile(out_, cells_[3]), out_ / "seed_6" / "bc" / "cell.json");
}

TEST_F(StudyCellsTest, MergeGivesBackTheSeedsResults) {
  const std::vector<StudySeedResult> seeds = {HandSeed(5, {"WHIRL", "BC"}), HandSeed(6, {"WHIRL", "BC"})};
  for (const StudySeedResult& r : seeds) {
    WriteCellResult(out_, r, "WHIRL", study_, CellTime{12.5, 20.0});
    WriteCellResult(out_, r, "BC", study_, std::nullopt);
  }
  EXPECT_TRUE(MissingCells(out_, cells_, study_).empty());
  const MergedCells merged = MergeStudyCells(out_, cells_, study_);
  EXPECT_DOUBLE_EQ(merged.cell_seconds, 25.0);  // the two timed cells
  ASSERT_EQ(merged.seeds.size(), 2u);
  const learner::WhirlConfig base;
  Json a = StudyResults(seeds, methods_, base, "cmd"), b = StudyResults(merged.seeds, methods_, base, "cmd");
  AddStudyIntervals(a, seeds, methods_, 200);
  AddStudyIntervals(b, merged.seeds, methods_, 200);
  EXPECT_EQ(a.dump(2), b.dump(2));
  EXPECT_EQ(merged.seeds[1].by_method.at("BC").at("drawer").at("test")[0].screened_out.at("collision"), 2);
}

TEST_F(StudyCellsTest, MergeNamesEveryCellNotDone) {
  const StudySeedResult r = HandSeed(5, {"WHIRL", "BC"});
  WriteCellResult(out_, r, "WHIRL", study_, std::nullopt);
  WriteCellResult(out_, r, "BC", Json{{"seeds", 3}}, std::nullopt);  // of another study
  EXPECT_EQ(MissingCells(out_, cells_, study_), (std::vector<int>{1, 2, 3}));
  try {
    MergeStudyCells(out_, cells_, study_);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("3 of 4 cells not done"), std::string::npos) << what;
    EXPECT_NE(what.find("cell 1 (seed 5, BC), cell 2 (seed 6, WHIRL), cell 3 (seed 6, BC)"), std::string::npos)
        << what;
  }
}

TEST_F(StudyCellsTest, MergeRefusesCellsThatDisagreeOnThePrior) {
  StudySeedResult r = HandSeed(5, {"WHIRL", "BC"});
  WriteCellResult(out_, r, "WHIRL", study_, std::nullopt);
  r.prior["drawer_a"]["success"] = true;
  r.prior["drawer_a"]["screen"] = "collision";
  WriteCellResult(out_, r, "BC", study_, std::nullopt);
  const std::vector<StudyCellId> seed5(cells_.begin(), cells_.begin() + 2);
  try {
    MergeStudyCells(out_, seed5, study_);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bc/cell.json: the prior differs from the other cells of seed 5"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace whirl::sim
