#pragma once
/// @file Collision shapes drawn through a real camera model: the robot's mask on a real robot
/// (learner/agent_agnostic.h, RobotMask) and every simulated camera (sim/rgbd_camera.h) share
/// this rasteriser. Shapes are triangulated and drawn into an ideal pinhole image with a z-buffer
/// (perspective-correct depth, a label and a Lambert-shaded colour per pixel), then mapped
/// through the camera's lens distortion, so depth and labels are exact up to the pixel grid.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "whirl/calibration/camera_model.h"
#include "whirl/common/pose.h"
#include "whirl/twin/robot_model.h"

namespace whirl::twin {

/// One shape to draw: a collision shape of a link whose pose in the world is X_WL.
struct RenderShape {
  CollisionShape shape;
  Pose X_WL = Pose::Identity();
  /// Body label written into the label image (0 = nothing; labels are the caller's).
  std::uint16_t label = 0;
  cv::Vec3b colour_bgr{180, 180, 180};
};

/// Every collision shape of a model at configuration q, placed by X_WB, labelled `label`.
std::vector<RenderShape> ShapesOf(const RobotModel& model, const Eigen::VectorXd& q,
                                  const Pose& X_WB, std::uint16_t label,
                                  const cv::Vec3b& colour_bgr);

/// The camera model of an image scaled by `scale` (0.25: 640×480 → 160×120): focal lengths and
/// principal point scaled (pixel centres kept: c' = (c + 0.5)·s − 0.5), distortion unchanged.
/// Throws std::invalid_argument for a scale <= 0 or one that leaves less than 8 px.
calibration::CameraModel ScaledCamera(const calibration::CameraModel& camera, double scale);

/// The ideal pinhole image shapes are drawn into before the lens: row-major buffers of
/// width × height, with the camera's focal lengths and the principal point (cx, cy).
struct IdealImage {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<float> z_m;               // +inf where nothing was drawn
  std::vector<std::uint16_t> label;     // 0 where nothing was drawn
  std::vector<cv::Vec3b> colour_bgr;    // a pale wall where nothing was drawn
};

class ShapeRenderer {
 public:
  /// Near clipping plane (m in C).
  static constexpr double kNearM = 0.02;

  /// Precomputes the lens mapping. Throws std::invalid_argument for an invalid camera model or
  /// one whose lens model inverts nowhere.
  ShapeRenderer(const calibration::CameraModel& camera, const Pose& X_WC);

  /// The shapes (those whose label is not in `hidden_labels`) drawn into the ideal image,
  /// shaded by a light from direction `light_W`.
  IdealImage Rasterise(const std::vector<RenderShape>& shapes,
                       const std::vector<std::uint16_t>& hidden_labels,
                       const Eigen::Vector3d& light_W) const;

  /// The labels through the lens (nearest ideal pixel): CV_16UC1 at the camera's size.
  cv::Mat Labels(const IdealImage& ideal) const;
  /// The colour through the lens (bilinear, so sub-pixel edges survive): CV_8UC3.
  cv::Mat Colour(const IdealImage& ideal) const;
  /// The index into the ideal image's buffers of output pixel (u, v), -1 where the lens model
  /// does not invert.
  int SourceIndex(int u, int v) const { return source_index_[v * camera_.width_px + u]; }

  const calibration::CameraModel& camera() const { return camera_; }
  const Pose& X_WC() const { return X_WC_; }

 private:
  calibration::CameraModel camera_;
  Pose X_WC_;
  int ideal_width_ = 0, ideal_height_ = 0;
  double ideal_cx_ = 0, ideal_cy_ = 0;
  std::vector<int> source_index_;  // -1 where the lens model does not invert
  cv::Mat map_x_, map_y_;          // the same, fractional, for bilinear colour
};

}  // namespace whirl::twin
