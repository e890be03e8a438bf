#pragma once
/// @file A picture of one printed tag through the lens model, its black square's corners exactly
/// where asked: for testing and benchmarking the tag detector against known corners.

#include <array>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "whirl/calibration/camera_model.h"
#include "whirl/calibration/tag_detector.h"

namespace whirl::sim {

/// Renders one tag (with its white border, on a dark plate) into an 8-bit grey image over what
/// `image_gray` holds, its black square's corners at `corners_px` (distorted pixels, TagCornersInT
/// order). Straight edges in the undistorted image, 4x4 supersampling.
void RenderTagImage(const calibration::CameraModel& camera, calibration::TagFamily family, int id,
                    const std::array<Eigen::Vector2d, 4>& corners_px, cv::Mat& image_gray);

}  // namespace whirl::sim
