#include "whirl/prior/prior.h"

#include <stdexcept>
#include <string>
#include <vector>

#include "phases.h"

namespace whirl::prior {

bool PriorOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(min_hand_score >= 0.0 && min_hand_score <= 1.0))
    return fail("min_hand_score must be in [0, 1]");
  if (max_gap_frames < 0) return fail("max_gap_frames must be >= 0");
  if (track_continuity_frames < 0) return fail("track_continuity_frames must be >= 0");
  if (!(max_jump_box_sizes_per_frame > 0.0)) return fail("max_jump_box_sizes_per_frame must be > 0");
  if (!(min_jump_box_sizes > 0.0)) return fail("min_jump_box_sizes must be > 0");
  if (sg_window_frames < 1 || sg_window_frames % 2 == 0) {
    return fail("sg_window_frames must be odd and positive");
  }
  if (sg_order < 0 || sg_order >= sg_window_frames) {
    return fail("sg_order must be in [0, sg_window_frames - 1]");
  }
  if (!(contact_threshold > 0.0 && contact_threshold < 1.0)) {
    return fail("contact_threshold must be in (0, 1)");
  }
  if (merge_gap_frames < 0) return fail("merge_gap_frames must be >= 0");
  if (min_contact_frames < 1) return fail("min_contact_frames must be >= 1");
  if (!(depth_scale_m_per_unit > 0.0)) return fail("depth_scale_m_per_unit must be positive");
  if (!(min_depth_m >= 0.0 && max_depth_m > min_depth_m)) {
    return fail("min_depth_m and max_depth_m must satisfy 0 <= min_depth_m < max_depth_m");
  }
  if (!(depth_box_fraction > 0.0 && depth_box_fraction <= 1.0)) {
    return fail("depth_box_fraction must be in (0, 1]");
  }
  if (!(depth_percentile >= 0.0 && depth_percentile < 1.0)) {
    return fail("depth_percentile must be in [0, 1)");
  }
  if (!(depth_cluster_m > 0.0)) return fail("depth_cluster_m must be positive");
  if (min_depth_pixels < 1) return fail("min_depth_pixels must be >= 1");
  if (!std::isfinite(hand_depth_offset_m)) return fail("hand_depth_offset_m must be finite");
  if (position_median_frames < 1 || position_median_frames % 2 == 0) {
    return fail("position_median_frames must be odd and positive");
  }
  if (!(approach_distance_m > 0.0)) return fail("approach_distance_m must be positive");
  if (approach_max_frames < 1) return fail("approach_max_frames must be >= 1");
  if (!(min_approach_m > 0.0 && min_approach_m <= approach_distance_m)) {
    return fail("min_approach_m must be in (0, approach_distance_m]");
  }
  if (!std::isfinite(yaw_min_rad)) return fail("yaw_min_rad must be finite");
  if (!(surface_radius_m > 0.0)) return fail("surface_radius_m must be positive");
  if (!(surface_box_grow >= 1.0)) return fail("surface_box_grow must be >= 1");
  if (!(surface_inlier_m > 0.0)) return fail("surface_inlier_m must be positive");
  if (surface_min_inliers < 3) return fail("surface_min_inliers must be >= 3");
  if (!(surface_max_from_approach_rad > 0.0 && surface_max_from_approach_rad <= M_PI / 2)) {
    return fail("surface_max_from_approach_rad must be in (0, pi/2]");
  }
  if (!(surface_max_tilt_rad > 0.0 && surface_max_tilt_rad <= M_PI / 2)) {
    return fail("surface_max_tilt_rad must be in (0, pi/2]");
  }
  if (!(grasp_fraction >= 0.0 && grasp_fraction <= 1.0))
    return fail("grasp_fraction must be in [0, 1]");
  return true;
}

HumanPrior ExtractHumanPrior(const Detections& detections, const DepthForFrame& depth_for_frame,
                             const calibration::CameraModel& camera, const Pose& X_BC,
                             const PriorOptions& options) {
  using namespace internal;
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("prior options: " + why);
  if (!camera.IsValid(&why)) throw std::invalid_argument("prior: camera: " + why);
  if (!X_BC.matrix().allFinite()) throw std::invalid_argument("prior: X_BC is not finite");
  if (!depth_for_frame) throw std::invalid_argument("prior: no depth source given");
  const FrameGrid grid = MakeFrameGrid(detections);

  HumanPrior prior;
  SideStats stats;
  prior.hand = ChooseHand(detections, options, grid.source, &stats);
  const std::vector<const HandDetection*> hand_of = TrackHand(grid, prior.hand, options, prior.track);
  const Run segment = ContactSegment(prior.track, options, grid.source, prior.hand, stats.contact);
  const LiftedTrack lifted =
      LiftTrack(grid, hand_of, segment, prior.hand, depth_for_frame, camera, X_BC, options);
  for (int i = 0; i < grid.n; ++i) {
    prior.track[i].p_BH_measured = lifted.measured[i];
    prior.track[i].p_BH = lifted.p_B[i];
  }
  SetWaypoints(grid, segment, lifted.p_B, prior);
  SetOrientation(lifted.p_B, lifted, hand_of[segment.begin], segment.begin, camera, X_BC, options,
                 prior);
  SetRoll(hand_of, segment, X_BC, prior);
  SetGrasp(hand_of, segment, options, prior);
  prior.psi = PackPsi(prior);
  return prior;
}

}  // namespace whirl::prior
