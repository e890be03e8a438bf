#include "whirl/sim/prior_trial.h"

#include <cmath>
#include <filesystem>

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
  // The prior of this demonstration passes the screen (its seed-1 prior is no borderline case:
  // docs/simulated-kitchen.md's prior study), and so it is executed.
  EXPECT_EQ(trial.verdict.reason, "ok") << trial.verdict.link << " " << trial.verdict.detail;
  EXPECT_EQ(trial.executed, trial.verdict.ok);
  if (trial.executed) {
    // The outcome against the task file's own criterion, written out here rather than through
    // IsSuccess (which computed trial.success): moved far enough in the goal's direction.
    const double end = trial.outcome.joint_end.at(task.object_joint);
    const double moved = task.goal == TaskGoal::kOpen ? end - task.object_start : task.object_start - end;
    EXPECT_EQ(trial.success, moved >= task.success.joint_displacement_min - 1e-9)
        << "moved " << moved << ", the task asks " << task.success.joint_displacement_min;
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
