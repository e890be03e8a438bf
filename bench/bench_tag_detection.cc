/// @file AprilTag detection: time per frame of the raw apriltag library and of whirl's
/// TagDetector::Detect + EstimateTagPose on the same synthetic 640x480 frames (one thread), and,
/// printed before the benchmarks run, the corner accuracy (px) on noise-free rendered tags.
/// Usage: bench_tag_detection [Google Benchmark flags]

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
}

#include "whirl/calibration/camera_model.h"
#include "whirl/calibration/tag_detector.h"
#include "whirl/common/pose.h"
#include "whirl/sim/tag_image.h"
#include "../tests/calibration/views.h"

namespace {

using whirl::calibration::CameraModel;
using whirl::Pose;
using whirl::calibration::TagDetection;
using whirl::calibration::TagDetector;
using whirl::calibration::TagDetectorOptions;
using whirl::calibration::TagFamily;

/// The benchmark frames (grey, converted once) and the camera that saw them.
struct Frames {
  CameraModel camera;
  double tag_size_m = 0.0;
  std::vector<cv::Mat> gray;
};

const Frames& BenchmarkFrames() {
  static const Frames frames = [] {
    const auto dataset = whirl::testing::RenderViews(whirl::testing::DrawnSetUp(0, 0));
    Frames f{dataset.camera, dataset.tag.size_m, {}};
    for (const auto& frame : dataset.frames) {
      cv::Mat gray;
      cv::cvtColor(frame.colour_bgr, gray, cv::COLOR_BGR2GRAY);
      f.gray.push_back(gray);
    }
    return f;
  }();
  return frames;
}

/// The raw library, configured as TagDetector configures it from TagDetectorOptions{}.
void BM_ApriltagRaw(benchmark::State& state) {
  const Frames& frames = BenchmarkFrames();
  const TagDetectorOptions defaults;
  std::unique_ptr<apriltag_family_t, decltype(&tag36h11_destroy)> family(tag36h11_create(),
                                                                         &tag36h11_destroy);
  std::unique_ptr<apriltag_detector_t, decltype(&apriltag_detector_destroy)> detector(
      apriltag_detector_create(), &apriltag_detector_destroy);
  apriltag_detector_t* td = detector.get();
  apriltag_detector_add_family_bits(td, family.get(), defaults.max_hamming);
  td->quad_decimate = static_cast<float>(state.range(0));
  td->quad_sigma = static_cast<float>(defaults.blur_sigma_px);
  td->refine_edges = defaults.refine_edges;
  td->decode_sharpening = defaults.decode_sharpening;
  td->nthreads = 1;
  size_t i = 0;
  int64_t detections = 0;
  for (auto _ : state) {
    const cv::Mat& gray = frames.gray[i++ % frames.gray.size()];
    image_u8_t im{gray.cols, gray.rows, static_cast<int32_t>(gray.step[0]), gray.data};
    zarray_t* found = apriltag_detector_detect(td, &im);
    detections += zarray_size(found);
    apriltag_detections_destroy(found);
  }
  state.counters["tags_per_frame"] =
      benchmark::Counter(static_cast<double>(detections), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_ApriltagRaw)->ArgName("decimate")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

/// whirl's detector and the per-detection pose (IPPE + LM, ambiguity check), as ObserveFrame runs;
/// the second argument 0 turns off the full-resolution retry on frames without a tag.
void BM_WhirlDetectAndPose(benchmark::State& state) {
  const Frames& frames = BenchmarkFrames();
  TagDetectorOptions options;
  options.decimate = static_cast<double>(state.range(0));
  options.retry_full_resolution = state.range(1) != 0;
  options.threads = 1;
  TagDetector detector(options);
  size_t i = 0;
  int64_t detections = 0;
  for (auto _ : state) {
    const cv::Mat& gray = frames.gray[i++ % frames.gray.size()];
    for (const TagDetection& d : detector.Detect(gray)) {
      benchmark::DoNotOptimize(
          whirl::calibration::EstimateTagPose(frames.camera, d, frames.tag_size_m));
      ++detections;
    }
  }
  state.counters["tags_per_frame"] =
      benchmark::Counter(static_cast<double>(detections), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_WhirlDetectAndPose)
    ->ArgNames({"decimate", "retry"})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({2, 0})
    ->Unit(benchmark::kMillisecond);

/// The pose step alone, on detections found once outside the timed loop.
void BM_EstimateTagPose(benchmark::State& state) {
  const Frames& frames = BenchmarkFrames();
  TagDetector detector;
  std::vector<TagDetection> detections;
  for (const cv::Mat& gray : frames.gray) {
    for (const TagDetection& d : detector.Detect(gray)) detections.push_back(d);
  }
  if (detections.empty()) {
    state.SkipWithError("no tag detected in the benchmark frames");
    return;
  }
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(whirl::calibration::EstimateTagPose(
        frames.camera, detections[i++ % detections.size()], frames.tag_size_m));
  }
}
BENCHMARK(BM_EstimateTagPose)->Unit(benchmark::kMicrosecond);

/// Tag poses 0.8-2.0 m from the camera, anywhere in the image, viewed up to 50 degrees off the
/// line of sight with any in-plane rotation; the whole tag (with its quiet zone) is in the image.
std::vector<Pose> DrawTagPoses(const CameraModel& camera, double size_m, int count,
                               std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U01(0.0, 1.0);
  constexpr double kPi = std::numbers::pi;
  // The outer edge of the quiet zone is within 2.4 half-edges of the centre for both families
  // (tag36h11: 6 of 4 cells, tagStandard41h12: 5.5 of 2.5 cells).
  const double outer_m = 2.4 * size_m / 2;
  std::vector<Pose> poses;
  while (static_cast<int>(poses.size()) < count) {
    const Eigen::Vector2d uv_px(camera.width_px * U01(rng), camera.height_px * U01(rng));
    const auto p_CT = camera.Deproject(uv_px, 0.8 + 1.2 * U01(rng));
    if (!p_CT) continue;
    // z_T along the line of sight (the tag faces the camera), then tilt and spin.
    const Eigen::Vector3d z = p_CT->normalized();
    const Eigen::Vector3d x = (Eigen::Vector3d::UnitX() - z.x() * z).normalized();
    Eigen::Matrix3d R_CT;
    R_CT << x, z.cross(x), z;
    const double azimuth = 2 * kPi * U01(rng);
    const double tilt = 50.0 * kPi / 180.0 * U01(rng);
    R_CT = R_CT *
           Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0)) *
           Eigen::AngleAxisd(2 * kPi * U01(rng), Eigen::Vector3d::UnitZ());
    Pose X_CT = Pose::Identity();
    X_CT.linear() = R_CT;
    X_CT.translation() = *p_CT;
    bool inside = true;
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const auto uv = camera.Project(X_CT * Eigen::Vector3d(sx * outer_m, sy * outer_m, 0));
        inside = inside && uv && camera.InImage(*uv, 2.0);
      }
    }
    if (inside) poses.push_back(X_CT);
  }
  return poses;
}

/// Renders each pose onto a flat grey background (no blur, no noise), detects it and prints the
/// error of the detected corners against the rendered ones.
void PrintCornerAccuracy(const CameraModel& camera, const std::vector<Pose>& poses, double size_m,
                         TagFamily family, double decimate) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> id_dist(0, whirl::calibration::TagFamilyCodeCount(family) - 1);
  TagDetectorOptions options;
  options.family = family;
  options.decimate = decimate;
  TagDetector detector(options);
  const auto corners_T = whirl::calibration::TagCornersInT(size_m);
  int detected = 0, corners = 0;
  double sum_sq_px2 = 0, max_px = 0, outward_px = 0;
  Eigen::Vector2d sum_px = Eigen::Vector2d::Zero();
  for (const Pose& X_CT : poses) {
    const int id = id_dist(rng);
    std::array<Eigen::Vector2d, 4> corners_px;
    for (int k = 0; k < 4; ++k) corners_px[k] = *camera.Project(X_CT * corners_T[k]);
    cv::Mat image(camera.height_px, camera.width_px, CV_8UC1, cv::Scalar(128));
    whirl::sim::RenderTagImage(camera, family, id, corners_px, image);
    for (const TagDetection& d : detector.Detect(image)) {
      if (d.id != id) continue;
      ++detected;
      const Eigen::Vector2d centre_px =
          (corners_px[0] + corners_px[1] + corners_px[2] + corners_px[3]) / 4;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d e_px = d.corners_px[k] - corners_px[k];
        sum_sq_px2 += e_px.squaredNorm();
        sum_px += e_px;
        max_px = std::max(max_px, e_px.norm());
        // Positive when the detected square is larger than the rendered one.
        outward_px += e_px.dot((corners_px[k] - centre_px).normalized());
        ++corners;
      }
      break;
    }
  }
  const double n = std::max(corners, 1);
  std::printf(
      "corner accuracy %-16s decimate %.0f: detected %3d/%zu, RMS %.3f px, max %.3f px, "
      "mean (%+.3f, %+.3f) px, mean outward %+.3f px\n",
      whirl::calibration::TagFamilyName(family).c_str(), decimate, detected, poses.size(),
      std::sqrt(sum_sq_px2 / n), max_px, sum_px.x() / n, sum_px.y() / n, outward_px / n);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  CameraModel camera;
  camera.distortion = {0.1, -0.2, 0.001, -0.001, 0.05};
  constexpr double kTagSizeM = 0.10;
  const std::vector<Pose> poses = DrawTagPoses(camera, kTagSizeM, 100, 1);
  for (TagFamily family : {TagFamily::kTag36h11, TagFamily::kTagStandard41h12}) {
    for (double decimate : {1.0, 2.0}) {
      PrintCornerAccuracy(camera, poses, kTagSizeM, family, decimate);
    }
  }
  std::fflush(stdout);

  const Frames& frames = BenchmarkFrames();
  std::printf("benchmark frames: %zu synthetic %dx%d frames (seed 0), converted to grey\n",
              frames.gray.size(), frames.camera.width_px, frames.camera.height_px);
  std::fflush(stdout);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
