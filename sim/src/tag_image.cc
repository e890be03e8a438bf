#include "whirl/sim/tag_image.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "whirl/calibration/tag_bitmap.h"

namespace whirl::sim {
namespace {

using Eigen::Vector2d;

Vector2d NormalizedToPixel(const calibration::CameraModel& cam, const Vector2d& xy_undistorted) {
  const Vector2d d = cam.Distort(xy_undistorted);
  return {cam.fx_px * d.x() + cam.cx_px, cam.fy_px * d.y() + cam.cy_px};
}

}  // namespace

void RenderTagImage(const calibration::CameraModel& camera, calibration::TagFamily family, int id,
                    const std::array<Vector2d, 4>& corners_px, cv::Mat& image) {
  CV_Assert(image.type() == CV_8UC1);
  const calibration::TagBitmap bm = calibration::MakeTagBitmap(family, id);
  // Tag plane coordinates in cells, centred, x right, y down (TagCornersInT order).
  const auto corners_cells = calibration::TagCornersInT(bm.border_cells);
  std::vector<cv::Point2f> src, dst;
  for (int k = 0; k < 4; ++k) {
    const auto xy = camera.PixelToNormalized(corners_px[k]);
    if (!xy) throw std::invalid_argument("RenderTagImage: corner outside the lens model");
    src.emplace_back(static_cast<float>(corners_cells[k].x()),
                     static_cast<float>(corners_cells[k].y()));
    dst.emplace_back(static_cast<float>(xy->x()), static_cast<float>(xy->y()));
  }
  // Double precision homography from 4 points.
  cv::Mat H = cv::getPerspectiveTransform(src, dst);
  Eigen::Matrix3d H_nt;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) H_nt(r, c) = H.at<double>(r, c);
  const Eigen::Matrix3d H_tn = H_nt.inverse();
  const double half_total = bm.total_cells / 2.0;
  const double white_edge = half_total + 1.0;  // quiet zone
  const double plate_edge = half_total + 2.5;  // the dark gripper plate the tag is glued on
  // Bounding box of the plate in the image.
  double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      for (double s = -1; s <= 1.0; s += 0.25) {  // edges bend under distortion
        const Eigen::Vector3d e = H_nt * Eigen::Vector3d(sx * plate_edge, s * sy * plate_edge, 1);
        const Eigen::Vector3d f = H_nt * Eigen::Vector3d(s * sx * plate_edge, sy * plate_edge, 1);
        for (const auto& g : {e, f}) {
          const Vector2d uv = NormalizedToPixel(camera, g.hnormalized());
          umin = std::min(umin, uv.x());
          umax = std::max(umax, uv.x());
          vmin = std::min(vmin, uv.y());
          vmax = std::max(vmax, uv.y());
        }
      }
    }
  }
  const int u0 = std::max(0, static_cast<int>(std::floor(umin)) - 1);
  const int u1 = std::min(image.cols - 1, static_cast<int>(std::ceil(umax)) + 1);
  const int v0 = std::max(0, static_cast<int>(std::floor(vmin)) - 1);
  const int v1 = std::min(image.rows - 1, static_cast<int>(std::ceil(vmax)) + 1);
  constexpr int kSub = 4;
  for (int v = v0; v <= v1; ++v) {
    for (int u = u0; u <= u1; ++u) {
      const double background = image.at<uint8_t>(v, u);
      double sum = 0;
      for (int i = 0; i < kSub; ++i) {
        for (int j = 0; j < kSub; ++j) {
          const Vector2d uv(u - 0.5 + (j + 0.5) / kSub, v - 0.5 + (i + 0.5) / kSub);
          const auto xy = camera.PixelToNormalized(uv);
          if (!xy) {
            sum += background;
            continue;
          }
          const Vector2d t = (H_tn * Eigen::Vector3d(xy->x(), xy->y(), 1)).hnormalized();
          const double ax = std::abs(t.x()), ay = std::abs(t.y());
          if (ax < half_total && ay < half_total) {
            const int c = std::clamp(static_cast<int>(std::floor(t.x() + half_total)), 0,
                                     bm.total_cells - 1);
            const int r = std::clamp(static_cast<int>(std::floor(t.y() + half_total)), 0,
                                     bm.total_cells - 1);
            sum += bm.px[r * bm.total_cells + c] > 127 ? 235.0 : 25.0;
          } else if (ax < white_edge && ay < white_edge) {
            sum += 235.0;
          } else if (ax < plate_edge && ay < plate_edge) {
            sum += 55.0;
          } else {
            sum += background;
          }
        }
      }
      image.at<uint8_t>(v, u) = cv::saturate_cast<uint8_t>(sum / (kSub * kSub));
    }
  }
}

}  // namespace whirl::sim
