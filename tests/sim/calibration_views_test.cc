#include "whirl/sim/calibration_views.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "test_tmp.h"
#include "whirl/calibration/camera_to_base.h"

namespace whirl::sim {
namespace {

// Issue 4: calibration from simulated tag views recovers the true X_BC within 5 mm and 0.3 deg.
class SimCalibrationTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SimCalibrationTest, SolveRecoversTheTrueCamera) {
  const std::filesystem::path root(WHIRL_SOURCE_DIR);
  const twin::RobotModel robot = twin::RobotModel::LoadUrdf(root / "assets/stretch/stretch.urdf");
  const Task task = LoadTaskYaml(root / "assets/tasks" / GetParam(), robot);
  const auto dir = whirl::testing::UniqueTempPath("whirl_sim_calibration");
  std::filesystem::remove_all(dir);
  SimCalibrationOptions o;
  o.seed = 7;
  const SimCalibrationTruth truth = WriteSimCalibrationDataset(task, robot, o, dir);
  ASSERT_EQ(truth.frames, 20);
  const calibration::CalibrationDataset ds = calibration::LoadCalibrationDataset(dir);
  calibration::TagDetector detector;
  std::vector<calibration::FrameReport> rejected;
  const auto obs = calibration::ExtractObservations(ds, detector, &rejected);
  const calibration::CalibrationResult r = calibration::SolveCameraToBase(ds.camera, ds.tag, obs, rejected, {});
  const double t_mm = (r.X_BC.translation() - truth.X_BC.translation()).norm() * 1e3;
  const double r_deg = RotationAngleBetween(r.X_BC.linear(), truth.X_BC.linear()) * 180 / M_PI;
  std::printf("%s: %d frames used, RMS %.2f px, X_BC error %.2f mm, %.3f deg\n", GetParam(),
              r.frames_used, r.rms_reprojection_px, t_mm, r_deg);
  EXPECT_LE(t_mm, 5.0);
  EXPECT_LE(r_deg, 0.3);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Tasks, SimCalibrationTest,
                         ::testing::Values("drawer_a.yaml", "door_b.yaml", "dishwasher_d.yaml"));

}  // namespace
}  // namespace whirl::sim
