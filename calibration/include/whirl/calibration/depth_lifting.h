#pragma once
/// @file Depth lifting: a depth frame aligned to the camera model turns into a point cloud in B,
/// p_BQ = X_BC * p_CQ with p_CQ = z * (x, y, 1) and (x, y) the undistorted normalized ray of the
/// pixel (docs/twin.md, "Depth lifting"; the data flow's `lift`: docs/architecture.md,
/// "Data flow").

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "whirl/calibration/camera_model.h"
#include "whirl/calibration/point_cloud.h"
#include "whirl/common/pose.h"

namespace whirl::calibration {

/// Steps run in this order: lift and range check, crop, voxel downsampling, outlier removal.
struct LiftOptions {
  /// Metres per unit of a CV_16UC1 depth image (RealSense: 0.001, millimetres). A CV_32FC1 image
  /// is in metres and ignores this.
  double depth_scale_m_per_unit = 0.001;
  /// Depths (z along the optical axis) outside [min_depth_m, max_depth_m] are invalid, as are 0
  /// and NaN. The D415 reports 0 itself below its minimum range (about 0.3 m at 640x480); 0.1 m
  /// drops spurious near readings, and 10 m is its maximum range.
  double min_depth_m = 0.1;
  double max_depth_m = 10.0;
  /// The frame the pose passed to Lift maps into, recorded in PointCloud::frame. "C" requires
  /// the identity pose (points stay in the camera frame).
  std::string frame = "B";
  /// Keep the image grid (width x height, NaN for invalid pixels) instead of a dense list of the
  /// valid points. Cannot be combined with voxel downsampling.
  bool organized = false;
  /// Keep only points inside this box (in `frame`, bounds inclusive).
  std::optional<Eigen::AlignedBox3f> crop_box;
  /// Voxel edge (m) for downsampling to the centroid of each occupied voxel; 0 = off. Voxels are
  /// aligned to the axes and origin of `frame`; the output is ordered by voxel (x index, then y,
  /// then z). At most 2e6 voxels along each axis of the cloud's extent (2 km at 1 mm).
  double voxel_m = 0.0;
  /// Statistical outlier removal (PCL StatisticalOutlierRemoval): a point whose mean distance to
  /// its `outlier_neighbours` nearest neighbours exceeds the mean of those distances by more than
  /// `outlier_stddev_mul` standard deviations is removed (NaN when organized). 0 = off. A k-d tree
  /// search: about 80 ms for 5e4 points (k = 8), so downsample first. 2 removes clear outliers;
  /// 1 (PCL's tutorial) also trims the edges of surfaces.
  int outlier_neighbours = 0;
  double outlier_stddev_mul = 2.0;

  /// True when the options are usable; otherwise writes the field at fault to `why`.
  bool IsValid(std::string* why) const;
};

/// Lifts depth frames of one camera. The undistorted ray of every pixel is computed once, at
/// construction, through CameraModel::PixelToNormalized (exact Brown-Conrady inversion, stored in
/// float); Lift is then a single pass over the depth image (bench_lifting: about 0.5 ms for
/// 640x480 on one core). Thread-safe: Lift is const.
class DepthLifter {
 public:
  /// Throws std::invalid_argument when the camera model is not valid.
  explicit DepthLifter(const CameraModel& camera);

  /// Points of a depth image (CV_16UC1 in units of `depth_scale_m_per_unit`, or CV_32FC1 in m,
  /// aligned to the camera and of its size), expressed in `options.frame` through X_BC. Throws
  /// std::invalid_argument for an empty image, another type, another size, invalid options, a
  /// non-finite pose, or frame "C" with a pose other than the identity.
  PointCloud Lift(const cv::Mat& depth, const Pose& X_BC, const LiftOptions& options = {}) const;
  /// As above, into `cloud`, reusing its memory from frame to frame.
  void Lift(const cv::Mat& depth, const Pose& X_BC, const LiftOptions& options,
            PointCloud* cloud) const;

  const CameraModel& camera() const { return camera_; }
  /// The undistorted normalized ray (x/z, y/z) of pixel (u, v); NaN where the distortion model
  /// could not be inverted (such pixels never give a point).
  Eigen::Vector2f Ray(int u, int v) const;

 private:
  CameraModel camera_;
  // Rays in structure-of-arrays layout, row-major, one entry per pixel.
  std::vector<float> ray_x_;
  std::vector<float> ray_y_;
  bool all_rays_valid_ = true;
};

/// One-shot DepthLifter(camera).Lift(depth, X_BC, options). It builds the ray table on every call
/// (about 16 ms at 640x480, against 0.5 ms for a lift); for a stream of frames keep a DepthLifter.
PointCloud LiftDepth(const cv::Mat& depth, const CameraModel& camera, const Pose& X_BC,
                     const LiftOptions& options = {});

}  // namespace whirl::calibration
