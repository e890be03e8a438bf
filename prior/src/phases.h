#pragma once
// Private to whirl::prior: the phases of ExtractHumanPrior (prior.cc), in the order it runs
// them, each in its own file — the hand's track (hand_track.cc), the contact segment
// (contact.cc), the track lifted into B (lifting.cc), the waypoints (waypoints.cc) and f_map's
// orientation and gripper (f_map.cc). The method and its reasoning: docs/prior.md.

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "whirl/calibration/camera_model.h"
#include "whirl/common/pose.h"
#include "whirl/prior/detections.h"
#include "whirl/prior/prior.h"

namespace whirl::prior::internal {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline const Eigen::Vector3d kNaN3{kNaN, kNaN, kNaN};

/// Linear interpolation across interior runs of at most `max_gap` missing samples.
template <typename T, typename IsMissing>
void FillGaps(std::vector<T>& v, int max_gap, IsMissing missing) {
  const int n = static_cast<int>(v.size());
  int last = -1;  // the last present sample
  for (int i = 0; i < n; ++i) {
    if (missing(i)) continue;
    if (last >= 0 && i - last - 1 > 0 && i - last - 1 <= max_gap) {
      for (int j = last + 1; j < i; ++j) {
        const double a = static_cast<double>(j - last) / (i - last);
        v[j] = (1.0 - a) * v[last] + a * v[i];
      }
    }
    last = i;
  }
}

// --- The hand's track (hand_track.cc). ---

/// Every frame index from the first line of detections.jsonl to the last.
struct FrameGrid {
  std::string source;  // the detections' file, for errors
  int first_frame = 0;
  int n = 0;
  std::vector<const DetectionFrame*> line_of;  // null where the file skips the frame
  /// "frame F (file:line)" of grid index i.
  std::string Where(int i) const;
};
/// Throws std::invalid_argument naming the file for no frames, frames out of order, or a span of
/// more than ten million frames.
FrameGrid MakeFrameGrid(const Detections& detections);

/// Frames in which a side's best hand is detected, and of those, in contact with an object.
struct SideStats {
  int detected = 0;
  int contact = 0;
};
/// The hand to follow (PriorOptions::hand; kAuto: the one in object contact most often) and its
/// counts. Throws std::invalid_argument when no hand, or not the one asked for, is ever detected
/// or ever in contact.
HandSide ChooseHand(const Detections& detections, const PriorOptions& options,
                    const std::string& source, SideStats* stats);

/// The chosen hand's track over the grid (PriorTrackSample's frame, t_s, detection, contact c_t
/// with gaps bridged, and its Savitzky-Golay smoothing) and the detection followed in each frame
/// (null where none).
std::vector<const HandDetection*> TrackHand(const FrameGrid& grid, HandSide side,
                                            const PriorOptions& options,
                                            std::vector<PriorTrackSample>& track);

// --- The contact segment (contact.cc). ---

/// Inclusive index ranges.
struct Run {
  int begin = 0;
  int end = 0;
  int length() const { return end - begin + 1; }
};
/// Runs where the smoothed contact exceeds the threshold, with runs separated by at most
/// `merge_gap` frames joined.
std::vector<Run> ContactRuns(const std::vector<double>& smoothed, double threshold, int merge_gap);
/// The longest run of at least min_contact_frames (the earliest of equals): [t_interaction,
/// t_end]. Throws std::invalid_argument naming the file when there is none.
Run ContactSegment(const std::vector<PriorTrackSample>& track, const PriorOptions& options,
                   const std::string& source, HandSide side, int contact_frames);

// --- The track in B (lifting.cc). ---

struct LiftedTrack {
  std::vector<Eigen::Vector3d> measured;  // p_BH of each frame's depth, NaN where none
  std::vector<Eigen::Vector3d> p_B;       // temporal median, gaps bridged
  cv::Mat depth_at_interaction;           // for the surface's normal (f_map, orientation)
};
/// The hand's surface depth at each detected frame through the camera and X_BC. Throws
/// std::invalid_argument for a depth frame of another type or size, and for no valid depth at
/// t_interaction or t_end (nor within max_gap_frames of them).
LiftedTrack LiftTrack(const FrameGrid& grid, const std::vector<const HandDetection*>& hand_of,
                      const Run& segment, HandSide side, const DepthForFrame& depth_for_frame,
                      const calibration::CameraModel& camera, const Pose& X_BC,
                      const PriorOptions& options);
/// Per-coordinate median over a centred window, at the finite samples (lifting.cc).
std::vector<Eigen::Vector3d> TemporalMedian(const std::vector<Eigen::Vector3d>& p, int window);

struct SurfaceFit {
  Eigen::Vector3d normal_B;  // unit, towards the camera
  int inliers = 0;
};
/// The plane of the surface around `centre_B` in one depth frame (lifting.cc).
std::optional<SurfaceFit> FitSurfaceAround(const cv::Mat& depth,
                                           const calibration::CameraModel& camera,
                                           const Pose& X_BC, const Eigen::Vector3d& centre_B,
                                           const std::array<double, 4>& bbox_px,
                                           const Eigen::Vector3d& approach_B,
                                           const PriorOptions& options);

// --- The waypoints (waypoints.cc). ---

/// A point of the track half way along its arc, and when the hand was there.
struct ArcPoint {
  Eigen::Vector3d p_B;
  double t_s = 0.0;
};
/// The arc length of the track's positions at `valid` from valid[0] to valid[last] (m).
double ArcLength(const std::vector<PriorTrackSample>& track, const std::vector<int>& valid,
                 int last);
/// The point half way along that arc (interpolated between the two samples around it);
/// valid[0]'s when the arc has no length.
ArcPoint HalfWayAlong(const std::vector<PriorTrackSample>& track, const std::vector<int>& valid,
                      int last);
/// h_interaction, h_end and h_mid (half way along the arc) with their frames and times.
void SetWaypoints(const FrameGrid& grid, const Run& segment,
                  const std::vector<Eigen::Vector3d>& p_B, HumanPrior& prior);

// --- f_map (f_map.cc). ---

/// Yaw and pitch: from the approach (the track's principal direction before the contact) or,
/// when PriorOptions::orientation_from_surface finds one, the surface's normal; neutral
/// otherwise.
void SetOrientation(const std::vector<Eigen::Vector3d>& p_B, const LiftedTrack& lifted,
                    const HandDetection* hand_at_interaction, int interaction,
                    const calibration::CameraModel& camera, const Pose& X_BC,
                    const PriorOptions& options, HumanPrior& prior);
/// Roll from the wrist's knuckle line over the contact segment, when the detector gives it.
void SetRoll(const std::vector<const HandDetection*>& hand_of, const Run& segment,
             const Pose& X_BC, HumanPrior& prior);
/// The gripper: closed when the segment is mostly object contact.
void SetGrasp(const std::vector<const HandDetection*>& hand_of, const Run& segment,
              const PriorOptions& options, HumanPrior& prior);
/// Ψ from the waypoints, the orientation and the gripper.
twin::Psi PackPsi(const HumanPrior& prior);

}  // namespace whirl::prior::internal
