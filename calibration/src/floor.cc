#include "whirl/calibration/floor.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace whirl::calibration {

namespace {

struct Plane {
  Eigen::Vector3d n;
  double d = 0.0;
};

// The depth frame's points in C, every stride_px-th pixel within max_range_m.
std::vector<Eigen::Vector3d> DepthPoints(const CameraModel& camera, const cv::Mat& depth,
                                         double depth_m_per_unit, const FloorOptions& options) {
  std::vector<Eigen::Vector3d> points;
  for (int v = 0; v < depth.rows; v += options.stride_px) {
    for (int u = 0; u < depth.cols; u += options.stride_px) {
      const uint16_t raw = depth.at<uint16_t>(v, u);
      if (raw == 0 || raw * depth_m_per_unit > options.max_range_m) continue;
      const auto p = camera.Deproject(Eigen::Vector2d(u, v), raw * depth_m_per_unit);
      if (p) points.push_back(*p);
    }
  }
  return points;
}

// Heights along up; the floor is the lowest height that many points share: the points within
// 12 cm of it (empty when no height is shared by enough). `h_floor` is that height.
std::vector<Eigen::Vector3d> FloorBand(const std::vector<Eigen::Vector3d>& points,
                                       const Eigen::Vector3d& up, const FloorOptions& options,
                                       double* h_floor_out) {
  std::vector<double> h(points.size());
  for (size_t i = 0; i < points.size(); ++i) h[i] = up.dot(points[i]);
  const double h_min = *std::min_element(h.begin(), h.end());
  const double h_max = *std::max_element(h.begin(), h.end());
  constexpr double kBin = 0.03;
  const int bins = static_cast<int>((h_max - h_min) / kBin) + 1;
  std::vector<int> count(bins, 0);
  for (double x : h) ++count[static_cast<int>((x - h_min) / kBin)];
  const int needed = std::max<int>(options.min_inliers / 2, static_cast<int>(0.03 * h.size()));
  int floor_bin = -1;
  for (int b = 0; b < bins; ++b) {
    if (count[b] >= needed) {
      floor_bin = b;
      break;
    }
  }
  if (floor_bin < 0) return {};
  const double h_floor = h_min + (floor_bin + 0.5) * kBin;
  *h_floor_out = h_floor;
  std::vector<Eigen::Vector3d> candidates;
  for (size_t i = 0; i < points.size(); ++i) {
    if (std::abs(h[i] - h_floor) < 0.12) candidates.push_back(points[i]);
  }
  return candidates;
}

// RANSAC over planes within max_tilt_rad of up (200 draws of three candidates): the plane with
// the most points within `tolerance`, and their count (-1 when no draw was a plane).
template <typename Tolerance>
Plane BestPlane(const std::vector<Eigen::Vector3d>& candidates, const Eigen::Vector3d& up,
                double h_floor, const FloorOptions& options, const Tolerance& tolerance,
                std::mt19937_64& rng, int* best_count_out) {
  std::uniform_int_distribution<size_t> pick(0, candidates.size() - 1);
  Eigen::Vector3d best_n = up;
  double best_d = -h_floor;
  int best_count = -1;
  for (int iter = 0; iter < 200; ++iter) {
    const Eigen::Vector3d& a = candidates[pick(rng)];
    const Eigen::Vector3d& b = candidates[pick(rng)];
    const Eigen::Vector3d& c = candidates[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    if (n.dot(up) < 0) n = -n;
    if (std::acos(std::clamp(n.dot(up), -1.0, 1.0)) > options.max_tilt_rad) continue;
    const double d = -n.dot(a);
    int in = 0;
    for (const auto& p : candidates) in += std::abs(n.dot(p) + d) < tolerance(p);
    if (in > best_count) {
      best_count = in;
      best_n = n;
      best_d = d;
    }
  }
  *best_count_out = best_count;
  return {best_n, best_d};
}

}  // namespace

std::optional<FloorObservation> FindFloor(const CameraModel& camera, const cv::Mat& depth,
                                          double depth_m_per_unit, const Eigen::Vector3d& up_C,
                                          const FloorOptions& options, std::uint64_t seed) {
  if (depth.type() != CV_16UC1) throw std::invalid_argument("depth frame is not 16-bit");
  const Eigen::Vector3d up = up_C.normalized();
  const std::vector<Eigen::Vector3d> points = DepthPoints(camera, depth, depth_m_per_unit, options);
  if (static_cast<int>(points.size()) < options.min_inliers) return std::nullopt;
  double h_floor = 0.0;
  const std::vector<Eigen::Vector3d> candidates = FloorBand(points, up, options, &h_floor);
  if (static_cast<int>(candidates.size()) < options.min_inliers) return std::nullopt;

  std::mt19937_64 rng(seed);
  auto tolerance = [&](const Eigen::Vector3d& p) {
    return std::max(0.005, 2.5 * options.noise.SigmaM(p.z(), camera.fx_px));
  };
  int best_count = -1;
  const Plane best = BestPlane(candidates, up, h_floor, options, tolerance, rng, &best_count);
  Eigen::Vector3d best_n = best.n;
  double best_d = best.d;
  if (best_count < options.min_inliers) return std::nullopt;
  // Weighted least-squares refinement on the inliers (weights 1/sigma^2 of the depth model, so
  // that the noisy far field, where walls meet the floor within the tolerance, counts little).
  std::vector<Eigen::Vector3d> inliers;
  for (int round = 0; round < 3; ++round) {
    inliers.clear();
    for (const auto& p : candidates) {
      if (std::abs(best_n.dot(p) + best_d) < tolerance(p)) inliers.push_back(p);
    }
    if (static_cast<int>(inliers.size()) < options.min_inliers) return std::nullopt;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    double weight_sum = 0;
    std::vector<double> weight(inliers.size());
    for (size_t i = 0; i < inliers.size(); ++i) {
      const double s = options.noise.SigmaM(inliers[i].z(), camera.fx_px);
      weight[i] = 1.0 / (s * s);
      centroid += weight[i] * inliers[i];
      weight_sum += weight[i];
    }
    centroid /= weight_sum;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (size_t i = 0; i < inliers.size(); ++i) {
      scatter += weight[i] * (inliers[i] - centroid) * (inliers[i] - centroid).transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
    Eigen::Vector3d n = es.eigenvectors().col(0);
    if (n.dot(up) < 0) n = -n;
    best_n = n;
    best_d = -n.dot(centroid);
  }
  FloorObservation floor;
  floor.n_C = best_n;
  floor.d_m = best_d;
  floor.inliers = static_cast<int>(inliers.size());
  std::shuffle(inliers.begin(), inliers.end(), rng);
  inliers.resize(std::min<size_t>(inliers.size(), options.max_points));
  floor.points_C = std::move(inliers);
  return floor;
}

}  // namespace whirl::calibration
