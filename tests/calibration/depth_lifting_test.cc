#include "whirl/calibration/depth_lifting.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "fixtures.h"

namespace whirl::calibration {
namespace {


CameraModel Small(int width, int height) {
  CameraModel c = whirl::testing::D415LikeCamera();
  const double s = width / 640.0;
  c.width_px = width;
  c.height_px = height;
  c.fx_px *= s;
  c.fy_px *= s;
  c.cx_px = (c.cx_px + 0.5) * s - 0.5;
  c.cy_px = (c.cy_px + 0.5) * s - 0.5;
  return c;
}

Pose SomeX_BC() {
  // A camera 1.2 m up, looking forward and down, as on a tripod beside the robot.
  Pose X_BC = Pose::Identity();
  X_BC.linear() = RotationExp(Eigen::Vector3d(-1.9, 0.3, -0.2));
  X_BC.translation() = Eigen::Vector3d(-0.4, 0.7, 1.2);
  return X_BC;
}

cv::Mat RandomDepthM(const CameraModel& c, std::uint64_t seed, double lo_m, double hi_m) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> U(static_cast<float>(lo_m), static_cast<float>(hi_m));
  cv::Mat depth(c.height_px, c.width_px, CV_32FC1);
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) depth.at<float>(v, u) = U(rng);
  }
  return depth;
}

LiftOptions InCamera(bool organized) {
  LiftOptions o;
  o.frame = "C";
  o.organized = organized;
  return o;
}

std::string ErrorOf(const DepthLifter& lifter, const cv::Mat& depth, const Pose& X,
                    const LiftOptions& o) {
  try {
    lifter.Lift(depth, X, o);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(DepthLiftingTest, EveryPixelReprojectsToItself) {
  const CameraModel c = whirl::testing::D415LikeCamera();
  const DepthLifter lifter(c);
  const cv::Mat depth = RandomDepthM(c, 1, 0.3, 4.0);
  const PointCloud cloud = lifter.Lift(depth, Pose::Identity(), InCamera(true));
  ASSERT_EQ(cloud.width, 640);
  ASSERT_EQ(cloud.height, 480);
  ASSERT_EQ(cloud.size(), 640u * 480u);
  EXPECT_EQ(cloud.frame, "C");
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3f& p = cloud.points[v * 640 + u];
      // z is copied from the image: exact.
      ASSERT_EQ(p.z(), depth.at<float>(v, u));
      const auto uv = c.Project(p.cast<double>());
      ASSERT_TRUE(uv);
      // Rays and points are stored in float (relative error <= 1 ulp, 6e-8, each): at |x| <= 0.6
      // and f = 615 px that is <= 5e-5 px; 1e-4 px leaves margin.
      ASSERT_NEAR((*uv - Eigen::Vector2d(u, v)).norm(), 0.0, 1e-4) << "pixel " << u << ", " << v;
    }
  }
}

TEST(DepthLiftingTest, RaysAreThoseOfTheCameraModel) {
  const CameraModel c = whirl::testing::D415LikeCamera();
  const DepthLifter lifter(c);
  std::mt19937_64 rng(2);
  std::uniform_int_distribution<int> U(0, 639), V(0, 479);
  for (int i = 0; i < 1000; ++i) {
    const int u = U(rng), v = V(rng);
    const auto xy = c.PixelToNormalized(Eigen::Vector2d(u, v));
    ASSERT_TRUE(xy);
    // Float storage of a double ray with |x| < 1: 6e-8.
    EXPECT_NEAR((lifter.Ray(u, v).cast<double>() - *xy).norm(), 0.0, 1e-7);
  }
  EXPECT_THROW(lifter.Ray(640, 0), std::invalid_argument);
}

TEST(DepthLiftingTest, PoseIsApplied) {
  const CameraModel c = whirl::testing::D415LikeCamera();
  const DepthLifter lifter(c);
  const cv::Mat depth = RandomDepthM(c, 3, 0.3, 4.0);
  const Pose X_BC = SomeX_BC();
  LiftOptions o;
  o.organized = true;
  const PointCloud cloud = lifter.Lift(depth, X_BC, o);
  EXPECT_EQ(cloud.frame, "B");
  std::mt19937_64 rng(4);
  std::uniform_int_distribution<int> U(0, 639), V(0, 479);
  for (int i = 0; i < 2000; ++i) {
    const int u = U(rng), v = V(rng);
    const auto p_CQ = c.Deproject(Eigen::Vector2d(u, v), depth.at<float>(v, u));
    ASSERT_TRUE(p_CQ);
    const Eigen::Vector3d p_BQ = X_BC * *p_CQ;
    // Float arithmetic on coordinates of a few metres: ~1e-6 m; 1e-5 m leaves margin.
    EXPECT_NEAR((cloud.points[v * 640 + u].cast<double>() - p_BQ).norm(), 0.0, 1e-5);
  }
}

TEST(DepthLiftingTest, InvalidPixelsAreDroppedOrNaN) {
  const CameraModel c = Small(64, 48);
  const DepthLifter lifter(c);
  cv::Mat depth(48, 64, CV_16UC1, cv::Scalar(1500));
  depth.at<std::uint16_t>(0, 0) = 0;        // no depth
  depth.at<std::uint16_t>(0, 1) = 50;       // below min_depth_m = 0.1
  depth.at<std::uint16_t>(10, 20) = 0;      // no depth
  depth.at<std::uint16_t>(47, 63) = 12000;  // beyond max_depth_m = 10
  // (v, u) of the invalid pixels.
  const int invalid[][2] = {{0, 0}, {0, 1}, {10, 20}, {47, 63}};

  const PointCloud dense = lifter.Lift(depth, Pose::Identity(), InCamera(false));
  EXPECT_EQ(dense.size(), 64u * 48u - 4u);
  EXPECT_EQ(dense.width, static_cast<int>(dense.size()));
  EXPECT_EQ(dense.height, 1);
  EXPECT_FALSE(dense.is_organized());
  std::string why;
  EXPECT_TRUE(dense.IsValid(&why)) << why;
  // Row-major order, skipping the invalid pixels: the first point is pixel (u, v) = (2, 0).
  const auto first = c.Deproject(Eigen::Vector2d(2, 0), 1.5);
  EXPECT_NEAR((dense.points[0].cast<double>() - *first).norm(), 0.0, 1e-5);

  const PointCloud organized = lifter.Lift(depth, Pose::Identity(), InCamera(true));
  ASSERT_EQ(organized.size(), 64u * 48u);
  EXPECT_TRUE(organized.IsValid(&why)) << why;
  int nan_count = 0;
  for (const auto& p : organized.points) nan_count += p.array().isNaN().all() ? 1 : 0;
  EXPECT_EQ(nan_count, 4);
  for (const auto& vu : invalid) {
    EXPECT_TRUE(organized.points[vu[0] * 64 + vu[1]].array().isNaN().all());
  }

  cv::Mat depth_m;
  depth.convertTo(depth_m, CV_32FC1, 0.001);
  depth_m.at<float>(5, 5) = std::numeric_limits<float>::quiet_NaN();
  depth_m.at<float>(5, 6) = std::numeric_limits<float>::infinity();
  depth_m.at<float>(5, 7) = -1.0f;
  EXPECT_EQ(lifter.Lift(depth_m, Pose::Identity(), InCamera(false)).size(), 64u * 48u - 7u);
}

TEST(DepthLiftingTest, RangeBoundsAreInclusive) {
  const CameraModel c = Small(64, 48);
  const DepthLifter lifter(c);
  LiftOptions o = InCamera(false);
  o.min_depth_m = 0.5;
  o.max_depth_m = 2.0;
  cv::Mat depth(48, 64, CV_16UC1, cv::Scalar(0));
  depth.at<std::uint16_t>(0, 0) = 499;
  depth.at<std::uint16_t>(0, 1) = 500;
  depth.at<std::uint16_t>(0, 2) = 2000;
  depth.at<std::uint16_t>(0, 3) = 2001;
  PointCloud cloud = lifter.Lift(depth, Pose::Identity(), o);
  ASSERT_EQ(cloud.size(), 2u);
  // 0.001 is not a float: z carries its 5e-8 relative rounding.
  EXPECT_NEAR(cloud.points[0].z(), 0.5, 1e-6);
  EXPECT_NEAR(cloud.points[1].z(), 2.0, 1e-6);

  cv::Mat depth_m(48, 64, CV_32FC1, cv::Scalar(0));
  depth_m.at<float>(0, 0) = std::nextafter(0.5f, 0.0f);
  depth_m.at<float>(0, 1) = 0.5f;
  depth_m.at<float>(0, 2) = 2.0f;
  depth_m.at<float>(0, 3) = std::nextafter(2.0f, 3.0f);
  EXPECT_EQ(lifter.Lift(depth_m, Pose::Identity(), o).size(), 2u);

  // A range no raw value reaches (0.1 mm units cover 0..6.5535 m) leaves nothing.
  o.depth_scale_m_per_unit = 0.0001;
  o.min_depth_m = 7.0;
  o.max_depth_m = 8.0;
  EXPECT_EQ(lifter.Lift(depth, Pose::Identity(), o).size(), 0u);
  o.organized = true;
  cloud = lifter.Lift(depth, Pose::Identity(), o);
  ASSERT_EQ(cloud.size(), 64u * 48u);
  EXPECT_TRUE(cloud.points[1].array().isNaN().all());
}

TEST(DepthLiftingTest, Uint16AndFloatInputsAgree) {
  const CameraModel c = whirl::testing::D415LikeCamera();
  const DepthLifter lifter(c);
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> raw(0, 6000);
  for (double scale : {0.001, 0.00025}) {
    cv::Mat depth(480, 640, CV_16UC1);
    cv::Mat depth_m(480, 640, CV_32FC1);
    for (int v = 0; v < 480; ++v) {
      for (int u = 0; u < 640; ++u) {
        const int r = raw(rng);
        depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(r);
        depth_m.at<float>(v, u) = static_cast<float>(r) * static_cast<float>(scale);
      }
    }
    LiftOptions o;
    o.organized = true;
    o.depth_scale_m_per_unit = scale;
    const Pose X_BC = SomeX_BC();
    const PointCloud a = lifter.Lift(depth, X_BC, o);
    const PointCloud b = lifter.Lift(depth_m, X_BC, o);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      const bool a_nan = a.points[i].hasNaN(), b_nan = b.points[i].hasNaN();
      ASSERT_EQ(a_nan, b_nan) << "pixel " << i << " scale " << scale;
      // Same float arithmetic on the same z: identical.
      if (!a_nan) {
        ASSERT_EQ(a.points[i], b.points[i]) << "pixel " << i;
      }
    }
  }
}

TEST(DepthLiftingTest, CropBoxInOutputFrame) {
  const CameraModel c = whirl::testing::D415LikeCamera();
  const DepthLifter lifter(c);
  const cv::Mat depth = RandomDepthM(c, 6, 0.5, 3.0);
  const Pose X_BC = SomeX_BC();
  const Eigen::AlignedBox3f box(Eigen::Vector3f(0.0f, -0.5f, 0.0f),
                                Eigen::Vector3f(2.0f, 1.5f, 1.0f));
  LiftOptions o;
  const PointCloud all = lifter.Lift(depth, X_BC, o);
  o.crop_box = box;
  const PointCloud cropped = lifter.Lift(depth, X_BC, o);
  std::size_t inside = 0;
  for (const auto& p : all.points) inside += box.contains(p) ? 1 : 0;
  ASSERT_GT(inside, 1000u);
  ASSERT_LT(inside, all.size());
  EXPECT_EQ(cropped.size(), inside);
  EXPECT_EQ(cropped.width, static_cast<int>(inside));
  for (const auto& p : cropped.points) EXPECT_TRUE(box.contains(p));
  EXPECT_EQ(CropToBox(all, box).points, cropped.points);

  o.organized = true;
  const PointCloud organized = lifter.Lift(depth, X_BC, o);
  ASSERT_EQ(organized.size(), all.size());
  std::size_t finite = 0;
  for (const auto& p : organized.points) {
    if (p.allFinite()) {
      ++finite;
      EXPECT_TRUE(box.contains(p));
    } else {
      EXPECT_TRUE(p.array().isNaN().all());
    }
  }
  EXPECT_EQ(finite, inside);
}

/// Checks that `voxels` holds exactly the centroid of each voxel of `dense` (grouped here with
/// std::map).
void ExpectVoxelCentroids(const PointCloud& dense, const PointCloud& voxels, double voxel_m) {
  using Key = std::tuple<int, int, int>;
  auto key_of = [voxel_m](const Eigen::Vector3f& p) {
    return Key(static_cast<int>(std::floor(p.x() / voxel_m)),
               static_cast<int>(std::floor(p.y() / voxel_m)),
               static_cast<int>(std::floor(p.z() / voxel_m)));
  };
  std::map<Key, std::pair<Eigen::Vector3d, int>> groups;
  for (const auto& p : dense.points) {
    auto& g = groups.try_emplace(key_of(p), Eigen::Vector3d::Zero(), 0).first->second;
    g.first += p.cast<double>();
    ++g.second;
  }
  ASSERT_EQ(voxels.size(), groups.size());
  EXPECT_EQ(voxels.width, static_cast<int>(voxels.size()));
  EXPECT_EQ(voxels.height, 1);
  // Ordered by voxel: the same order as the map's.
  auto it = groups.begin();
  for (const auto& p : voxels.points) {
    ASSERT_EQ(key_of(p), it->first);
    // The centroid, rounded to float once: 1e-6 m at a few metres.
    EXPECT_NEAR((p.cast<double>() - it->second.first / it->second.second).norm(), 0.0, 1e-6);
    ++it;
  }
}

TEST(DepthLiftingTest, VoxelDownsamplingLeavesOneCentroidPerVoxel) {
  const CameraModel c = whirl::testing::D415LikeCamera();
  const DepthLifter lifter(c);
  const cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(1500));  // a wall 1.5 m in front
  LiftOptions o = InCamera(false);
  const PointCloud dense = lifter.Lift(depth, Pose::Identity(), o);
  ASSERT_EQ(dense.size(), 640u * 480u);
  o.voxel_m = 0.02;
  const PointCloud voxels = lifter.Lift(depth, Pose::Identity(), o);
  ExpectVoxelCentroids(dense, voxels, 0.02);
  // The wall spans about 1.56 m x 1.17 m at 1.5 m: ~4600 voxels of 2 cm, a few more where the
  // distorted border cuts voxels. One voxel per 2 cm square, within 10 %.
  const double expected = (1.5 * 640 / 615.2) * (1.5 * 480 / 614.8) / (0.02 * 0.02);
  EXPECT_NEAR(static_cast<double>(voxels.size()), expected, 0.1 * expected);
}

TEST(DepthLiftingTest, FineVoxelsOverALargeExtent) {
  // 1 mm voxels over metres need more than 32 bits of voxel key: the 64-bit path.
  const CameraModel c = Small(160, 120);
  const DepthLifter lifter(c);
  const cv::Mat depth = RandomDepthM(c, 9, 0.3, 4.0);
  LiftOptions o;
  const PointCloud dense = lifter.Lift(depth, SomeX_BC(), o);
  o.voxel_m = 0.001;
  ExpectVoxelCentroids(dense, lifter.Lift(depth, SomeX_BC(), o), 0.001);
  // Beyond 2e6 voxels along an axis the key would overflow: refused, naming the field.
  o.voxel_m = 1e-7;
  EXPECT_NE(ErrorOf(lifter, depth, SomeX_BC(), o).find("voxel_m"), std::string::npos);
}

TEST(DepthLiftingTest, OutlierRemovalRemovesIsolatedPoints) {
  const CameraModel c = Small(160, 120);
  const DepthLifter lifter(c);
  cv::Mat depth(120, 160, CV_16UC1, cv::Scalar(1500));
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> U(0, 159), V(0, 119);
  std::map<int, bool> isolated;  // pixel index
  while (isolated.size() < 15) {
    const int u = U(rng), v = V(rng);
    depth.at<std::uint16_t>(v, u) = 600;  // 0.9 m in front of the wall, far from any neighbour
    isolated[v * 160 + u] = true;
  }
  LiftOptions o = InCamera(true);
  o.outlier_neighbours = 8;
  o.outlier_stddev_mul = 2.0;
  const PointCloud organized = lifter.Lift(depth, Pose::Identity(), o);
  ASSERT_EQ(organized.size(), 160u * 120u);
  std::size_t kept_wall = 0;
  for (std::size_t i = 0; i < organized.size(); ++i) {
    const bool finite = organized.points[i].allFinite();
    if (isolated.count(static_cast<int>(i))) {
      EXPECT_FALSE(finite) << "isolated pixel " << i << " was kept";
    } else {
      kept_wall += finite ? 1 : 0;
    }
  }
  // A uniform grid has no statistical outliers; the wall's border and the holes the isolated
  // pixels leave may lose a few points: keep >= 99 %.
  EXPECT_GE(kept_wall, static_cast<std::size_t>(0.99 * (160 * 120 - 15)));

  o.organized = false;
  const PointCloud dense = lifter.Lift(depth, Pose::Identity(), o);
  EXPECT_EQ(dense.width, static_cast<int>(dense.size()));
  EXPECT_EQ(dense.size(), kept_wall);
  for (const auto& p : dense.points) EXPECT_GT(p.z(), 1.4f);
}

TEST(DepthLiftingTest, OutputBufferIsReused) {
  const CameraModel c = Small(64, 48);
  const DepthLifter lifter(c);
  const cv::Mat depth = RandomDepthM(c, 8, 0.05, 3.0);
  PointCloud cloud;
  lifter.Lift(depth, SomeX_BC(), {}, &cloud);
  const PointCloud fresh_dense = lifter.Lift(depth, SomeX_BC(), {});
  EXPECT_EQ(cloud.points, fresh_dense.points);
  EXPECT_EQ(cloud.width, fresh_dense.width);
  LiftOptions o = InCamera(true);
  lifter.Lift(depth, Pose::Identity(), o, &cloud);
  EXPECT_EQ(cloud.height, 48);
  EXPECT_EQ(cloud.frame, "C");
  lifter.Lift(depth, SomeX_BC(), {}, &cloud);
  EXPECT_EQ(cloud.points, fresh_dense.points);
  EXPECT_EQ(cloud.height, 1);
  EXPECT_EQ(cloud.frame, "B");
  EXPECT_EQ(LiftDepth(depth, c, SomeX_BC()).points, fresh_dense.points);
}

TEST(DepthLiftingTest, PixelsWithoutAnInverseGiveNoPoint) {
  // Strong barrel distortion folds over inside the image corners: there Distort is not
  // invertible and PixelToNormalized fails.
  CameraModel c = Small(64, 48);
  c.distortion = {-0.9, 0.0, 0.0, 0.0, 0.0};
  const DepthLifter lifter(c);
  int without_ray = 0;
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      const bool has = c.PixelToNormalized(Eigen::Vector2d(u, v)).has_value();
      EXPECT_EQ(has, lifter.Ray(u, v).allFinite());
      without_ray += has ? 0 : 1;
    }
  }
  ASSERT_GT(without_ray, 0);
  const cv::Mat depth(48, 64, CV_16UC1, cv::Scalar(1000));
  EXPECT_EQ(lifter.Lift(depth, Pose::Identity(), InCamera(false)).size(),
            static_cast<std::size_t>(64 * 48 - without_ray));
  const PointCloud organized = lifter.Lift(depth, Pose::Identity(), InCamera(true));
  int nan_count = 0;
  for (const auto& p : organized.points) nan_count += p.array().isNaN().all() ? 1 : 0;
  EXPECT_EQ(nan_count, without_ray);
}

TEST(DepthLiftingTest, BadInputIsNamed) {
  const CameraModel c = Small(64, 48);
  const DepthLifter lifter(c);
  const cv::Mat good(48, 64, CV_16UC1, cv::Scalar(1000));
  const Pose I = Pose::Identity();
  EXPECT_NE(ErrorOf(lifter, cv::Mat(), I, {}).find("empty"), std::string::npos);
  EXPECT_NE(ErrorOf(lifter, cv::Mat(48, 64, CV_8UC1), I, {}).find("type CV_8UC1"),
            std::string::npos);
  EXPECT_NE(ErrorOf(lifter, cv::Mat(48, 64, CV_32FC3), I, {}).find("type CV_32FC3"),
            std::string::npos);
  EXPECT_NE(ErrorOf(lifter, cv::Mat(480, 640, CV_16UC1), I, {})
                .find("640x480 px but the camera model is 64x48"),
            std::string::npos);
  LiftOptions o;
  o.organized = true;
  o.voxel_m = 0.01;
  EXPECT_NE(ErrorOf(lifter, good, I, o).find("organized"), std::string::npos);
  o = {};
  o.max_depth_m = 0.05;
  EXPECT_NE(ErrorOf(lifter, good, I, o).find("max_depth_m"), std::string::npos);
  o = {};
  o.crop_box = Eigen::AlignedBox3f(Eigen::Vector3f(1, 1, 1), Eigen::Vector3f(0, 2, 2));
  EXPECT_NE(ErrorOf(lifter, good, I, o).find("crop_box"), std::string::npos);
  o = {};
  o.outlier_neighbours = -1;
  EXPECT_NE(ErrorOf(lifter, good, I, o).find("outlier_neighbours"), std::string::npos);
  o = {};
  o.depth_scale_m_per_unit = 0;
  EXPECT_NE(ErrorOf(lifter, good, I, o).find("depth_scale_m_per_unit"), std::string::npos);
  EXPECT_NE(ErrorOf(lifter, good, SomeX_BC(), InCamera(false)).find("identity"), std::string::npos);
  Pose bad = I;
  bad.translation().x() = std::nan("");
  EXPECT_NE(ErrorOf(lifter, good, bad, {}).find("non-finite"), std::string::npos);
  CameraModel no_size = c;
  no_size.width_px = 0;
  EXPECT_THROW(DepthLifter{no_size}, std::invalid_argument);
}

}  // namespace
}  // namespace whirl::calibration
