#include "solver_phases.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>


namespace whirl::calibration::internal {

using Eigen::Vector2d;
using Eigen::Vector3d;

CalibrationResult MakeReport(const BundleAdjustment& solution, const Eigen::MatrixXd& covariance,
                             const TagConfig& tag, const std::vector<FrameObservation>& observations,
                             const std::vector<FrameReport>& rejected, const FloorFrames& floors,
                             const SolverOptions& options) {
  const int n = static_cast<int>(observations.size());
  const std::vector<bool>& used = solution.used();
  const auto corners_T = TagCornersInT(tag.size_m);
  CalibrationResult result;
  result.X_BC = solution.X_BC();
  result.X_MT = solution.X_MT();
  result.camera = solution.camera();
  result.intrinsics_refined = options.refine_intrinsics;
  for (int i = 0; i < 3; ++i) {
    result.stddev_rotation_rad[i] = std::sqrt(covariance(i, i));
    result.stddev_translation_m[i] = std::sqrt(covariance(3 + i, 3 + i));
  }
  result.corner_sigma_px = solution.sigma_px();
  const Pose X_CB = solution.X_BC().inverse();
  double sum_sq = 0;
  int corners = 0;
  for (const auto& r : rejected) {
    result.frames.push_back(r);
    result.frames.back().used = false;
  }
  double floor_sq = 0;
  for (int i = 0; i < n; ++i) {
    FrameReport rep;
    rep.sample_index = observations[i].sample_index;
    rep.image = observations[i].image;
    rep.used = used[i];
    rep.reason = solution.reasons()[i];
    rep.rms_px = solution.FrameRms(i);
    rep.floor_used = used[i] && !floors.points_C[i].empty();
    const int frame_index = static_cast<int>(result.frames.size());
    for (int k = 0; k < 4; ++k) {
      const auto uv = solution.camera().Project(X_CB * observations[i].X_BM * solution.X_MT() * corners_T[k]);
      result.residuals.push_back({frame_index, k, observations[i].corners_px[k], uv.value_or(Vector2d(NAN, NAN))});
      if (used[i] && uv) {
        sum_sq += (*uv - observations[i].corners_px[k]).squaredNorm();
        ++corners;
      }
    }
    if (used[i]) {
      for (const Vector3d& p_C : floors.points_C[i]) {
        const double z = (solution.X_BC() * p_C).z();
        floor_sq += z * z;
        ++result.floor_points;
      }
    }
    result.frames.push_back(rep);
  }
  std::sort(result.frames.begin(), result.frames.end(),
            [](const FrameReport& a, const FrameReport& b) { return a.sample_index < b.sample_index; });
  // Keep residuals pointing at the right frames after sorting.
  std::map<int, int> position;
  for (size_t i = 0; i < result.frames.size(); ++i) position[result.frames[i].sample_index] = static_cast<int>(i);
  for (size_t idx = 0; idx < result.residuals.size(); ++idx) {
    result.residuals[idx].frame = position[observations[idx / 4].sample_index];
  }
  result.rms_reprojection_px = corners > 0 ? std::sqrt(sum_sq / corners) : 0.0;
  result.floor_rms_m = result.floor_points > 0 ? std::sqrt(floor_sq / result.floor_points) : 0.0;
  result.frames_used = static_cast<int>(std::count(used.begin(), used.end(), true));
  result.frames_rejected = static_cast<int>(result.frames.size()) - result.frames_used;
  return result;
}

}  // namespace whirl::calibration::internal
