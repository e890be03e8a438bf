#pragma once
/// @file A simulated RGB-D camera (a D415 at X_WC): colour, depth (uint16 mm with the D415 noise
/// model), a per-pixel body label, AprilTag textures, and renders with chosen bodies hidden (the
/// robot removed). Shapes are rasterised into an ideal pinhole image with a z-buffer, then mapped
/// through the camera's lens distortion, so depth and labels are exact up to the pixel grid.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "whirl/calibration/camera_model.h"
#include "whirl/calibration/floor.h"
#include "whirl/calibration/tag_detector.h"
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

/// An AprilTag printed on a surface: its black square of edge `size_m` centred at X_WT (tag frame
/// T: x right, y down as the tag is read, z into the tag), with its white border.
struct RenderTag {
  calibration::TagFamily family = calibration::TagFamily::kTag36h11;
  int id = 0;
  double size_m = 0.1;
  Pose X_WT = Pose::Identity();
  std::uint16_t label = 0;
};

struct RgbdOptions {
  /// Add D415 depth noise (sigma_z = z^2 * subpixel / (f * baseline)), dropouts and the left
  /// invalid band; otherwise depth is exact (rounded to mm).
  bool depth_noise = true;
  calibration::DepthNoiseModel noise;
  double dropout_fraction = 0.01;
  /// Width of the D400's invalid band on the left of the aligned depth at 640 px (scaled).
  int invalid_band_px_at_640 = 40;
  double min_depth_m = 0.2;
  double max_depth_m = 10.0;
  /// Colour: sensor noise (DN) and a light direction for Lambert shading (in W).
  double colour_noise_dn = 2.0;
  /// Gaussian blur of the colour image (px): the D415 colour optics' point spread.
  double colour_blur_px = 0.5;
  Eigen::Vector3d light_W = Eigen::Vector3d(0.3, 0.5, 1.0);
  /// Labels whose shapes are not drawn (e.g. the robot's, for the render with the robot removed).
  std::vector<std::uint16_t> hidden_labels;
  std::uint64_t seed = 0;
};

struct RgbdFrame {
  cv::Mat colour_bgr;  // CV_8UC3
  cv::Mat depth_mm;    // CV_16UC1, 0 = no depth
  cv::Mat label;       // CV_16UC1, 0 = background
};

class SimulatedRgbdCamera {
 public:
  /// Precomputes the lens mapping. Throws std::invalid_argument for an invalid camera model.
  SimulatedRgbdCamera(const calibration::CameraModel& camera, const Pose& X_WC);

  RgbdFrame Render(const std::vector<RenderShape>& shapes, const std::vector<RenderTag>& tags,
                   const RgbdOptions& options = {}) const;

  const calibration::CameraModel& camera() const { return camera_; }
  const Pose& X_WC() const { return X_WC_; }

 private:
  calibration::CameraModel camera_;
  Pose X_WC_;
  // The ideal pinhole image the shapes are rasterised into, and each output pixel's position in
  // it (nearest sample).
  int ideal_width_ = 0, ideal_height_ = 0;
  double ideal_cx_ = 0, ideal_cy_ = 0;
  std::vector<int> source_index_;  // -1 where the lens model does not invert
  cv::Mat map_x_, map_y_;          // the same, fractional, for bilinear colour
};

/// Every collision shape of a model at configuration q, placed by X_WB, labelled `label`.
std::vector<RenderShape> ShapesOf(const RobotModel& model, const Eigen::VectorXd& q, const Pose& X_WB,
                                  std::uint16_t label, const cv::Vec3b& colour_bgr);

}  // namespace whirl::twin
