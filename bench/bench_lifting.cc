/// @file Depth lifting: time per 640x480 uint16 frame (one thread) of DepthLifter::Lift, plain,
/// organized and with 2 cm voxels, against per-pixel CameraModel::Deproject (Newton undistortion
/// for every pixel, no ray table). The frame is a synthetic wall seen at an angle through a
/// D415-like distorted camera, with D415 depth noise, every pixel valid.
/// Usage: bench_lifting [Google Benchmark flags], e.g.
///   bench_lifting --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <cmath>
#include <cstdint>
#include <random>

#include <benchmark/benchmark.h>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "whirl/calibration/camera_model.h"
#include "whirl/calibration/depth_lifting.h"
#include "whirl/calibration/floor.h"
#include "whirl/calibration/point_cloud.h"
#include "whirl/common/pose.h"

#include "fixtures.h"

namespace {

using whirl::calibration::CameraModel;
using whirl::calibration::DepthLifter;
using whirl::calibration::LiftOptions;
using whirl::calibration::PointCloud;
using whirl::Pose;

CameraModel D415Like() { return whirl::testing::D415LikeCamera(); }

/// A camera 1.2 m above the floor looking 35 degrees down at a wall 2 m ahead.
Pose BenchX_BC() {
  Pose X_BC = Pose::Identity();
  // Optical frame (z forward, x right, y down) pitched down about B's y axis.
  Eigen::Matrix3d R_B_level;
  R_B_level << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  X_BC.linear() = Eigen::AngleAxisd(0.61, Eigen::Vector3d::UnitY()).toRotationMatrix() * R_B_level;
  X_BC.translation() = Eigen::Vector3d(0.0, 0.0, 1.2);
  return X_BC;
}

struct Scene {
  CameraModel camera = D415Like();
  Pose X_BC = BenchX_BC();
  cv::Mat depth_mm;
};

const Scene& BenchScene() {
  static const Scene scene = [] {
    Scene s;
    s.depth_mm.create(s.camera.height_px, s.camera.width_px, CV_16UC1);
    // The wall x = 2 m in B, expressed in C: n_C . p_C = d.
    const Eigen::Vector3d n_C = s.X_BC.linear().transpose() * Eigen::Vector3d::UnitX();
    const double d = 2.0 - s.X_BC.translation().x();
    const whirl::calibration::DepthNoiseModel noise;
    std::mt19937_64 rng(11);
    std::normal_distribution<double> N(0.0, 1.0);
    for (int v = 0; v < s.camera.height_px; ++v) {
      for (int u = 0; u < s.camera.width_px; ++u) {
        const Eigen::Vector2d xy = *s.camera.PixelToNormalized(Eigen::Vector2d(u, v));
        const double z = d / n_C.dot(Eigen::Vector3d(xy.x(), xy.y(), 1.0));
        const double z_noisy = z + noise.SigmaM(z, s.camera.fx_px) * N(rng);
        s.depth_mm.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(z_noisy * 1e3));
      }
    }
    return s;
  }();
  return scene;
}

void RunLift(benchmark::State& state, const LiftOptions& options) {
  const Scene& s = BenchScene();
  const DepthLifter lifter(s.camera);
  PointCloud cloud;
  for (auto _ : state) {
    lifter.Lift(s.depth_mm, s.X_BC, options, &cloud);
    benchmark::DoNotOptimize(cloud.points.data());
    benchmark::ClobberMemory();
  }
  state.counters["points"] = static_cast<double>(cloud.size());
}

void BM_Lift(benchmark::State& state) { RunLift(state, LiftOptions{}); }

void BM_LiftOrganized(benchmark::State& state) {
  LiftOptions o;
  o.organized = true;
  RunLift(state, o);
}

void BM_LiftVoxel2cm(benchmark::State& state) {
  LiftOptions o;
  o.voxel_m = 0.02;
  RunLift(state, o);
}

/// A new cloud every frame: includes allocating (and page-faulting) the 3.7 MB of points.
void BM_LiftNewCloud(benchmark::State& state) {
  const Scene& s = BenchScene();
  const DepthLifter lifter(s.camera);
  for (auto _ : state) {
    PointCloud cloud = lifter.Lift(s.depth_mm, s.X_BC);
    benchmark::DoNotOptimize(cloud.points.data());
  }
}

/// Voxels then statistical outlier removal (k = 8) on the ~1e4 voxel centroids.
void BM_LiftVoxel2cmOutliers(benchmark::State& state) {
  LiftOptions o;
  o.voxel_m = 0.02;
  o.outlier_neighbours = 8;
  RunLift(state, o);
}

/// Building the ray table: once per camera.
void BM_DepthLifterConstruction(benchmark::State& state) {
  const Scene& s = BenchScene();
  for (auto _ : state) {
    DepthLifter lifter(s.camera);
    benchmark::DoNotOptimize(&lifter);
  }
}

/// Baseline without the ray table: CameraModel::Deproject (double Newton) per pixel.
void BM_DeprojectPerPixel(benchmark::State& state) {
  const Scene& s = BenchScene();
  std::vector<Eigen::Vector3f> points(static_cast<std::size_t>(s.depth_mm.total()));
  for (auto _ : state) {
    std::size_t n = 0;
    for (int v = 0; v < s.depth_mm.rows; ++v) {
      for (int u = 0; u < s.depth_mm.cols; ++u) {
        const std::uint16_t raw = s.depth_mm.at<std::uint16_t>(v, u);
        if (raw == 0) continue;
        const auto p_C = s.camera.Deproject(Eigen::Vector2d(u, v), raw * 0.001);
        if (p_C) points[n++] = (s.X_BC * *p_C).cast<float>();
      }
    }
    benchmark::DoNotOptimize(points.data());
    benchmark::ClobberMemory();
  }
}

BENCHMARK(BM_Lift)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LiftOrganized)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LiftVoxel2cm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LiftNewCloud)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LiftVoxel2cmOutliers)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DepthLifterConstruction)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DeprojectPerPixel)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
