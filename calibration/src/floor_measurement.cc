#include "solver_phases.h"

#include <cmath>
#include <optional>
#include <vector>

#include "whirl/calibration/floor.h"

namespace whirl::calibration::internal {

using Eigen::Vector3d;

FloorFrames FindFloors(const CameraModel& camera, const std::vector<FrameObservation>& observations,
                       const Pose& X_BC_initial, const FloorOptions& options) {
  const int n = static_cast<int>(observations.size());
  FloorFrames out;
  out.points_C.resize(n);
  const Vector3d up_C = X_BC_initial.linear().transpose() * Vector3d::UnitZ();
  for (int i = 0; i < n; ++i) {
    if (observations[i].depth.empty()) continue;
    const auto floor = FindFloor(camera, observations[i].depth, observations[i].depth_m_per_unit,
                                 up_C, options, 1000 + observations[i].sample_index);
    if (!floor) continue;
    out.points_C[i] = floor->points_C;
    out.heights_m.push_back(floor->d_m);
    out.normals_C.push_back(floor->n_C);
  }
  return out;
}

std::optional<FloorMeasurement> CombineFloors(const FloorFrames& floors,
                                              const FloorOptions& options) {
  if (floors.heights_m.empty()) return std::nullopt;
  const std::vector<double>& floor_heights = floors.heights_m;
  const std::vector<Vector3d>& floor_normals = floors.normals_C;
  const int k = static_cast<int>(floor_heights.size());
  Vector3d n_sum = Vector3d::Zero();
  double d_sum = 0;
  for (int i = 0; i < k; ++i) {
    n_sum += floor_normals[i];
    d_sum += floor_heights[i];
  }
  const Vector3d n_mean = n_sum.normalized();
  const double d_mean = d_sum / k;
  double var_tilt = 0, var_d = 0;
  for (int i = 0; i < k; ++i) {
    var_tilt += (floor_normals[i] - n_mean).squaredNorm() / 2.0;
    var_d += (floor_heights[i] - d_mean) * (floor_heights[i] - d_mean);
  }
  const double stat_tilt = k > 1 ? std::sqrt(var_tilt / (k - 1) / k) : 0.01;
  const double stat_d = k > 1 ? std::sqrt(var_d / (k - 1) / k) : 0.01;
  return FloorMeasurement{n_mean, d_mean, std::hypot(stat_tilt, options.systematic_tilt_rad),
                          std::hypot(stat_d, options.systematic_height_m)};
}

}  // namespace whirl::calibration::internal
