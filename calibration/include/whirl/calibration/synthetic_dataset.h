#pragma once
/// @file Synthetic calibration datasets with ground truth: a D415-like camera (640x480, fx ~ 615,
/// plumb_bob distortion) watching a Stretch-like robot move an AprilTag fixed to its gripper, with
/// rendered colour frames (corner noise, blur, lighting) and aligned depth frames (D415 noise model)
/// that see the floor. Noise models and their sources are in docs/calibration.md.

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "whirl/calibration/camera_model.h"
#include "whirl/calibration/dataset.h"
#include "whirl/common/pose.h"

namespace whirl::calibration {

enum class SyntheticMotion {
  /// Lift, arm, base translation and rotation, wrist yaw, pitch and roll (dex wrist).
  kDexWrist,
  /// Lift, arm, base translation and rotation and wrist yaw only: every rotation about vertical axes.
  kYawOnly,
};

struct SyntheticDatasetOptions {
  /// Draws the poses and every noise.
  std::uint64_t seed = 0;
  /// Draws the camera placement, its intrinsics and the tag mount; the same camera seed with
  /// different seeds gives new frames of the same set-up.
  std::uint64_t camera_seed = 0;
  int poses = 20;
  SyntheticMotion motion = SyntheticMotion::kDexWrist;
  /// 1σ Gaussian noise (px) added to each rendered tag corner.
  double corner_noise_px = 0.5;
  bool depth = true;
  /// Write the nominal mount offset as tag.yaml's X_MT_prior (the true mount differs from it by
  /// draws of the prior's own stddev).
  bool mount_prior = false;
  double mount_prior_stddev_m = 0.003;
  double mount_prior_stddev_rad = 0.035;
  /// 1σ error (m per joint) of the robot's reported joint positions (encoders, backlash).
  double joint_noise_m = 0.0;
  /// 1σ of the depth camera's systematic relative scale error, drawn once per camera seed
  /// (0.001 = 0.1 %, a D415 after Intel's tare calibration; see docs/calibration.md).
  double depth_scale_error_stddev = 0.001;
  TagFamily family = TagFamily::kTag36h11;
  int tag_id = 0;
  double tag_size_m = 0.10;
  /// Shifts the camera (in B, m) after it is placed, e.g. to test `calibrate check`.
  Eigen::Vector3d camera_shift_m = Eigen::Vector3d::Zero();

  bool IsValid(std::string* why) const;
};

struct SyntheticFrame {
  cv::Mat image_bgr;  // CV_8UC3
  cv::Mat depth_mm;   // CV_16UC1, 0 = no depth; empty without depth
  Pose X_BM;          // as the robot reports it (with joint noise)
  Pose X_BM_true;
  /// The tag corners as rendered (true projection plus corner noise), OpenCV pixel convention.
  std::array<Eigen::Vector2d, 4> corners_px;
};

struct SyntheticDataset {
  CameraModel camera;
  TagConfig tag;
  Pose X_BC;  // ground truth
  Pose X_MT;  // ground truth
  std::vector<SyntheticFrame> frames;
};

/// Throws std::invalid_argument on invalid options, std::runtime_error when no visible poses can
/// be found.
SyntheticDataset GenerateSyntheticDataset(const SyntheticDatasetOptions& options);

/// Writes camera.yaml, tag.yaml, samples.jsonl, frames/NNN.png, depth/NNN.png and
/// ground_truth.yaml (X_BC, X_MT).
void WriteSyntheticDataset(const SyntheticDataset& dataset, const std::filesystem::path& folder);

/// A tag's printed bitmap: `total_cells` square (row-major, 0 or 255, row 0 at the top as the tag
/// is read); the detector's corners are those of the centred `border_cells` black square.
struct TagBitmap {
  int total_cells = 0;
  int border_cells = 0;
  std::vector<std::uint8_t> px;
};
/// Throws std::invalid_argument for an id outside the family.
TagBitmap MakeTagBitmap(TagFamily family, int id);

/// Reads X_BC from a ground_truth.yaml written by WriteSyntheticDataset.
Pose LoadGroundTruthX_BC(const std::filesystem::path& path);

/// Renders one tag (with its white border) into an 8-bit grey image over `background`, its black
/// square's corners at `corners_px` (distorted pixels, TagCornersInT order). Straight edges in the
/// undistorted image, 4x4 supersampling. Used by the synthetic dataset and by tests.
void RenderTag(const CameraModel& camera, TagFamily family, int id,
               const std::array<Eigen::Vector2d, 4>& corners_px, cv::Mat& image_gray);

}  // namespace whirl::calibration
