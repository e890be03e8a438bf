#include "whirl/calibration/synthetic_dataset.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "test_tmp.h"
#include <opencv2/core.hpp>

#include "whirl/calibration/dataset.h"

namespace whirl::calibration {
namespace {

TEST(SyntheticDatasetTest, SameSeedSameData) {
  SyntheticDatasetOptions o;
  o.poses = 4;
  o.seed = 9;
  const SyntheticDataset a = GenerateSyntheticDataset(o);
  const SyntheticDataset b = GenerateSyntheticDataset(o);
  ASSERT_EQ(a.frames.size(), 4u);
  EXPECT_TRUE(a.X_BC.isApprox(b.X_BC, 0.0));
  for (size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_EQ(cv::norm(a.frames[i].image_bgr, b.frames[i].image_bgr, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.frames[i].depth_mm, b.frames[i].depth_mm, cv::NORM_INF), 0.0);
  }
  o.camera_seed = 10;
  const SyntheticDataset c = GenerateSyntheticDataset(o);
  EXPECT_FALSE(c.X_BC.isApprox(a.X_BC, 1e-6));
}

TEST(SyntheticDatasetTest, CameraSeedKeepsTheSetUp) {
  SyntheticDatasetOptions o;
  o.poses = 3;
  o.seed = 1;
  o.camera_seed = 4;
  const SyntheticDataset a = GenerateSyntheticDataset(o);
  o.seed = 2;
  const SyntheticDataset b = GenerateSyntheticDataset(o);
  EXPECT_TRUE(a.X_BC.isApprox(b.X_BC, 1e-15));
  EXPECT_TRUE(a.X_MT.isApprox(b.X_MT, 1e-15));
  EXPECT_FALSE(a.frames[0].X_BM.isApprox(b.frames[0].X_BM, 1e-6));
}

TEST(SyntheticDatasetTest, WrittenDatasetLoads) {
  const auto dir = whirl::testing::UniqueTempPath("whirl_synth_test");
  std::filesystem::remove_all(dir);
  SyntheticDatasetOptions o;
  o.poses = 3;
  o.mount_prior = true;
  const SyntheticDataset ds = GenerateSyntheticDataset(o);
  WriteSyntheticDataset(ds, dir);
  const CalibrationDataset loaded = LoadCalibrationDataset(dir);
  ASSERT_EQ(loaded.samples.size(), 3u);
  EXPECT_TRUE(loaded.samples[1].depth.has_value());
  EXPECT_TRUE(loaded.samples[2].X_BM.isApprox(ds.frames[2].X_BM, 1e-9));
  EXPECT_TRUE(loaded.tag.X_MT_prior.has_value());
  EXPECT_DOUBLE_EQ(loaded.camera.fx_px, ds.camera.fx_px);
  std::filesystem::remove_all(dir);
}

TEST(SyntheticDatasetTest, RejectsBadOptions) {
  SyntheticDatasetOptions o;
  o.poses = 1;
  EXPECT_THROW(GenerateSyntheticDataset(o), std::invalid_argument);
  o = {};
  o.corner_noise_px = -1;
  EXPECT_THROW(GenerateSyntheticDataset(o), std::invalid_argument);
}

}  // namespace
}  // namespace whirl::calibration
