#pragma once
/// @file AprilTag detection through the apriltag library (Olson 2011; Wang & Olson 2016), with
/// corners in OpenCV's pixel convention, undistorted through the camera model, and the tag's pose
/// in C with the planar two-fold ambiguity resolved.
///
/// Tag frame T (apriltag convention): origin at the tag centre, x to the right and y down as the
/// printed tag is read, z into the tag. Corner k of a detection is TagCornersInT(size)[k].

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "whirl/calibration/camera_model.h"
#include "whirl/common/pose.h"

struct image_u8;  // apriltag's grey image (apriltag/common/image_types.h)

namespace whirl::calibration {

enum class TagFamily { kTag36h11, kTagStandard41h12 };

/// "tag36h11" or "tagStandard41h12"; throws std::invalid_argument otherwise.
TagFamily ParseTagFamily(const std::string& name);
std::string TagFamilyName(TagFamily family);
/// How many distinct codes the family has (ids run 0 .. count-1).
int TagFamilyCodeCount(TagFamily family);

struct TagDetectorOptions {
  TagFamily family = TagFamily::kTag36h11;
  /// apriltag quad_decimate: quads are found on a half-resolution image, edges are then refined
  /// at full resolution. 2 is 4x faster than 1 at the same corner accuracy (bench_tag_detection).
  double decimate = 2.0;
  /// When a decimated search finds no tag, search the image again at full resolution: a tag
  /// under about 24 px a side (5 cm at 1.3 m with a D415) is often lost on the half-resolution
  /// image. Costs a second search only on frames without a tag.
  bool retry_full_resolution = true;
  /// apriltag quad_sigma (px): Gaussian blur before segmentation; 0 = none.
  double blur_sigma_px = 0.0;
  bool refine_edges = true;
  double decode_sharpening = 0.25;
  int threads = 1;
  /// Bits the decoder may correct; fewer means fewer false positives.
  int max_hamming = 1;
  /// Detections with a smaller apriltag decision margin are dropped.
  double min_decision_margin = 20.0;

  bool IsValid(std::string* why) const;
};

struct TagDetection {
  int id = -1;
  int hamming = 0;
  double decision_margin = 0.0;
  /// Corners in the raw (distorted) image, OpenCV pixel convention, in TagCornersInT order.
  std::array<Eigen::Vector2d, 4> corners_px;
};

/// The four corners of the black square (edge `size_m`) in T, in detection order.
std::array<Eigen::Vector3d, 4> TagCornersInT(double size_m);

/// Owns an apriltag detector and family (RAII). Not thread-safe: one per thread.
class TagDetector {
 public:
  explicit TagDetector(const TagDetectorOptions& options = {});
  ~TagDetector();
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;

  /// Detects tags in an 8-bit grey or BGR image.
  std::vector<TagDetection> Detect(const cv::Mat& image);
  const TagDetectorOptions& options() const { return options_; }

 private:
  // One apriltag search with quads found at `decimate`.
  std::vector<TagDetection> DetectAt(const ::image_u8* im, double decimate);
  struct Impl;
  TagDetectorOptions options_;
  std::unique_ptr<Impl> impl_;
};

struct TagPoseEstimate {
  Pose X_CT;
  /// RMS reprojection error (px) of the chosen solution and of the other planar solution.
  double rms_px = 0.0;
  double rms_alternative_px = 0.0;
  /// The other planar (two-fold ambiguity) solution.
  Pose X_CT_alternative;
  /// True when the other solution's RMS is within 1 px of the chosen one's: with realistic corner
  /// noise this frame alone cannot tell them apart, and the chosen pose may be the mirror one
  /// (for a 10 cm tag at 1.5 m with 0.5 px noise, about 8 % of frames pick it).
  bool ambiguous = false;
};

/// Pose of the tag in C from its corners, by IPPE on undistorted corners (both planar solutions),
/// refined by Levenberg-Marquardt. Throws std::runtime_error if the corners cannot be undistorted.
TagPoseEstimate EstimateTagPose(const CameraModel& camera, const TagDetection& detection,
                                double size_m);

}  // namespace whirl::calibration
