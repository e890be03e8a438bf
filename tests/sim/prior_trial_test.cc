#include "whirl/sim/prior_trial.h"

#include <cmath>
#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include "source_dir.h"

#include "test_tmp.h"
#include "whirl/sim/setup.h"

namespace whirl::sim {
namespace {

namespace fs = std::filesystem;

using whirl::testing::kSource;

// One trial per task type, end to end. The 3 cm is a median over >= 20 seeds per task
// (`whirl sim prior-study`, docs/simulated-kitchen.md); a single trial is bounded looser, by what
// the study measured for one demonstration: w_interaction within 4 cm (the box centre's 2.5 cm
// offset plus depth and calibration error), w_mid and w_end within 10 cm (a contact segment that
// ends 11 frames late on the withdrawal, or early under an occluding door, moves them 5-9 cm).
// Then: the fingers close across the bar (the bar at least 60 degrees from the closing axis,
// GraspOptions' crossing angle), and an outcome that agrees with the task's criterion.
class PriorTrialTest : public ::testing::TestWithParam<const char*> {};

TEST_P(PriorTrialTest, DemonstrationToOutcome) {
  const Task task = LoadTaskYaml(kSource / "assets/tasks" / GetParam());
  const twin::RobotModel robot = twin::RobotModel::LoadUrdf(task.robot_urdf);
  const twin::StretchIk ik(robot);
  // The kitchen's one calibration: the AprilTag estimate from 12 rendered tag views.
  const auto calibration_dir = whirl::testing::UniqueTempPath(std::string("prior_trial_") + GetParam());
  const Pose X_BC = CalibrateSimTask(task, robot, calibration_dir, 12, 0);
  std::filesystem::remove_all(calibration_dir);
  const PriorTrial trial = RunPriorTrial(task, robot, ik, /*seed=*/1, X_BC);
  ASSERT_TRUE(trial.prior_ok) << trial.prior_error;
  EXPECT_LT(trial.error_interaction_m, 0.04);
  EXPECT_LT(trial.error_mid_m, 0.10);
  EXPECT_LT(trial.error_end_m, 0.10);
  EXPECT_GT(trial.closing_to_bar_rad, 60.0 * M_PI / 180.0);
  const std::set<std::string> reasons = {"ok", "workspace", "ik", "joint_limit", "velocity", "self_collision",
                                         "scene_collision"};
  EXPECT_TRUE(reasons.count(trial.verdict.reason)) << trial.verdict.reason;
  EXPECT_EQ(trial.executed, trial.verdict.ok);
  // Where the robot follows the hand only part of the way, the part it follows is in reach.
  if (trial.prior.reach.limited) {
    EXPECT_NE(trial.verdict.reason, "joint_limit") << trial.verdict.detail;
  }
  if (trial.executed) {
    const double end = trial.outcome.joint_end.at(task.object_joint);
    EXPECT_EQ(trial.success, IsSuccess(task, end));
  } else {
    EXPECT_FALSE(trial.success);
  }
}

INSTANTIATE_TEST_SUITE_P(Tasks, PriorTrialTest, ::testing::Values("drawer_a.yaml", "door_a.yaml", "dishwasher_a.yaml"),
                         [](const auto& info) {
                           std::string name = info.param;
                           return name.substr(0, name.find('.'));
                         });

}  // namespace
}  // namespace whirl::sim
