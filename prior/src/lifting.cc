#include "phases.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

namespace whirl::prior::internal {

using calibration::CameraModel;
using Eigen::Vector3d;

// The plane of the surface around `centre_B` in one depth frame (PriorOptions::
// orientation_from_surface): the pixels (every second row and column) whose points lie within
// surface_radius_m of the centre, outside the hand's box grown by surface_box_grow; a RANSAC
// plane (a fixed seed: the same frame gives the same plane) with surface_inlier_m, refitted by
// least squares to its inliers. Only planes whose normal lies within surface_max_from_approach_rad
// of the approach direction are candidates. nullopt when fewer than 3 points or no candidate.
std::optional<SurfaceFit> FitSurfaceAround(const cv::Mat& depth, const CameraModel& camera,
                                           const Pose& X_BC, const Vector3d& centre_B,
                                           const std::array<double, 4>& bbox_px,
                                           const Vector3d& approach_B,
                                           const PriorOptions& options) {
  const double min_facing = std::cos(options.surface_max_from_approach_rad);
  const double cx = 0.5 * (bbox_px[0] + bbox_px[2]), cy = 0.5 * (bbox_px[1] + bbox_px[3]);
  const double hw = 0.5 * options.surface_box_grow * (bbox_px[2] - bbox_px[0]);
  const double hh = 0.5 * options.surface_box_grow * (bbox_px[3] - bbox_px[1]);
  std::vector<Vector3d> points;
  const double r2 = options.surface_radius_m * options.surface_radius_m;
  for (int v = 0; v < depth.rows; v += 2) {
    const auto* row = depth.ptr<std::uint16_t>(v);
    for (int u = 0; u < depth.cols; u += 2) {
      if (std::abs(u - cx) <= hw && std::abs(v - cy) <= hh) continue;
      const double z = row[u] * options.depth_scale_m_per_unit;
      if (row[u] == 0 || z < options.min_depth_m || z > options.max_depth_m) continue;
      const auto p_C = camera.Deproject(Eigen::Vector2d(u, v), z);
      if (!p_C) continue;
      const Vector3d p_B = X_BC * *p_C;
      if ((p_B - centre_B).squaredNorm() <= r2) points.push_back(p_B);
    }
  }
  const int n = static_cast<int>(points.size());
  if (n < 3) return std::nullopt;
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> pick(0, n - 1);
  Vector3d best_normal = Vector3d::Zero();
  Vector3d best_point = Vector3d::Zero();
  int best_count = -1;
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d& a = points[pick(rng)];
    const Vector3d& b = points[pick(rng)];
    const Vector3d& c = points[pick(rng)];
    const Vector3d normal = (b - a).cross(c - a);
    if (normal.norm() < 1e-9) continue;
    const Vector3d unit = normal.normalized();
    // Only a surface the hand came towards: a side panel beside the handle is not its front.
    if (std::abs(unit.dot(approach_B)) < min_facing) continue;
    int count = 0;
    for (const Vector3d& p : points) count += std::abs(unit.dot(p - a)) <= options.surface_inlier_m;
    if (count > best_count) {
      best_count = count;
      best_normal = unit;
      best_point = a;
    }
  }
  if (best_count < 3) return std::nullopt;
  Vector3d mean = Vector3d::Zero();
  std::vector<Vector3d> inliers;
  for (const Vector3d& p : points) {
    if (std::abs(best_normal.dot(p - best_point)) <= options.surface_inlier_m) inliers.push_back(p);
  }
  for (const Vector3d& p : inliers) mean += p;
  mean /= static_cast<double>(inliers.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Vector3d& p : inliers) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Vector3d normal = eig.eigenvectors().col(0);  // the smallest eigenvalue's
  const Vector3d camera_B = X_BC.translation();
  if (normal.dot(camera_B - mean) < 0) normal = -normal;
  return SurfaceFit{normal.normalized(), static_cast<int>(inliers.size())};
}

// Per-coordinate median over a centred window, at the samples that are finite (a missing sample
// stays missing; FillGaps decides about it). Neighbours enter in symmetric pairs (i - j, i + j),
// both finite, so that next to a gap or an end the window shrinks instead of leaning to one side:
// a one-sided window would lag a moving hand by a frame or more.
std::vector<Vector3d> TemporalMedian(const std::vector<Vector3d>& p, int window) {
  const int n = static_cast<int>(p.size());
  const int half = window / 2;
  std::vector<Vector3d> out(n, kNaN3);
  std::vector<double> values;
  for (int i = 0; i < n; ++i) {
    if (!p[i].allFinite()) continue;
    for (int k = 0; k < 3; ++k) {
      values.assign(1, p[i][k]);
      for (int j = 1; j <= half && i - j >= 0 && i + j < n; ++j) {
        if (p[i - j].allFinite() && p[i + j].allFinite()) {
          values.push_back(p[i - j][k]);
          values.push_back(p[i + j][k]);
        }
      }
      const size_t m = values.size() / 2;
      std::nth_element(values.begin(), values.begin() + m, values.end());
      double median = values[m];
      if (values.size() % 2 == 0) {
        median = 0.5 * (median + *std::max_element(values.begin(), values.begin() + m));
      }
      out[i][k] = median;
    }
  }
  return out;
}

LiftedTrack LiftTrack(const FrameGrid& grid, const std::vector<const HandDetection*>& hand_of,
                      const Run& segment, HandSide side, const DepthForFrame& depth_for_frame,
                      const CameraModel& camera, const Pose& X_BC, const PriorOptions& options) {
  const int n = grid.n, first_frame = grid.first_frame;
  const std::string& source = grid.source;
  const char* side_name = HandSideName(side);
  LiftedTrack out;
  std::vector<Vector3d>& measured = out.measured;
  measured.assign(n, kNaN3);
  for (int i = 0; i < n; ++i) {
    const HandDetection* h = hand_of[i];
    if (h == nullptr) continue;
    const cv::Mat depth = depth_for_frame(first_frame + i);
    if (i == segment.begin) out.depth_at_interaction = depth;
    if (depth.type() != CV_16UC1 || depth.cols != camera.width_px ||
        depth.rows != camera.height_px) {
      throw std::invalid_argument(
          source + ": depth frame for " + grid.Where(i) + ": expected a CV_16UC1 image of " +
          std::to_string(camera.width_px) + "x" + std::to_string(camera.height_px) +
          " (the colour camera's size), got type " + std::to_string(depth.type()) + " of " +
          std::to_string(depth.cols) + "x" + std::to_string(depth.rows));
    }
    const std::optional<double> z = HandSurfaceDepthM(depth, h->bbox_px, options);
    if (!z) continue;
    const auto p_C = camera.Deproject(h->CentrePx(), *z + options.hand_depth_offset_m);
    if (p_C) measured[i] = X_BC * *p_C;
  }
  out.p_B = TemporalMedian(measured, options.position_median_frames);
  std::vector<Vector3d>& p_B = out.p_B;
  FillGaps(p_B, options.max_gap_frames, [&](int i) { return !p_B[i].allFinite(); });
  for (const auto& [i, what] : {std::pair{segment.begin, "t_interaction"}, std::pair{segment.end, "t_end"}}) {
    if (!p_B[i].allFinite()) {
      throw std::invalid_argument(
          source + ": no valid depth in the " + side_name + " hand's box at " + grid.Where(i) + ", " +
          what + " (nor within " + std::to_string(options.max_gap_frames) +
          " frames of it): check that the depth frames are aligned to the colour camera and the "
          "hand is within the depth range");
    }
  }
  return out;
}

}  // namespace whirl::prior::internal

namespace whirl::prior {

std::optional<double> HandSurfaceDepthM(const cv::Mat& depth, const std::array<double, 4>& bbox_px,
                                        const PriorOptions& options) {
  if (depth.type() != CV_16UC1) {
    throw std::invalid_argument("hand depth: the depth frame is not CV_16UC1");
  }
  const double cx = 0.5 * (bbox_px[0] + bbox_px[2]), cy = 0.5 * (bbox_px[1] + bbox_px[3]);
  const double hw = 0.5 * options.depth_box_fraction * (bbox_px[2] - bbox_px[0]);
  const double hh = 0.5 * options.depth_box_fraction * (bbox_px[3] - bbox_px[1]);
  // Pixel centres inside the central box; a box narrower than a pixel keeps its centre pixel.
  auto range = [](double c, double h, int size, int* lo, int* hi) {
    *lo = static_cast<int>(std::ceil(c - h));
    *hi = static_cast<int>(std::floor(c + h));
    if (*lo > *hi) *lo = *hi = static_cast<int>(std::lround(c));
    *lo = std::max(*lo, 0);
    *hi = std::min(*hi, size - 1);
  };
  int u_lo, u_hi, v_lo, v_hi;
  range(cx, hw, depth.cols, &u_lo, &u_hi);
  range(cy, hh, depth.rows, &v_lo, &v_hi);
  std::vector<double> z;
  for (int v = v_lo; v <= v_hi; ++v) {
    const auto* row = depth.ptr<std::uint16_t>(v);
    for (int u = u_lo; u <= u_hi; ++u) {
      const double d = row[u] * options.depth_scale_m_per_unit;
      if (row[u] != 0 && d >= options.min_depth_m && d <= options.max_depth_m) z.push_back(d);
    }
  }
  if (static_cast<int>(z.size()) < options.min_depth_pixels) return std::nullopt;
  std::sort(z.begin(), z.end());
  const size_t first = static_cast<size_t>(std::floor(options.depth_percentile * (z.size() - 1)));
  const double z_near = z[first];
  size_t last = first;
  while (last + 1 < z.size() && z[last + 1] <= z_near + options.depth_cluster_m) ++last;
  const size_t count = last - first + 1;
  const size_t mid = first + count / 2;
  return count % 2 == 1 ? z[mid] : 0.5 * (z[mid - 1] + z[mid]);
}

}  // namespace whirl::prior
