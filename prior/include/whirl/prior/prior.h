#pragma once
/// @file The human prior of one demonstration video (paper, "Extracting Human Priors" and
/// "Converting Human Priors to Robot Priors"): from the 100DOH hand detections and the aligned
/// depth frames, where and when the hand touched the object (t_interaction, t_end), the hand's
/// 3-D waypoints h_interaction, h_mid, h_end in the robot base frame B, and f_map's Stretch
/// heuristics for the wrist orientation and the gripper, packed into the 13-number action Ψ
/// (docs/notation.md). Every heuristic and its reasoning: docs/prior.md. The file of a prior
/// (prior.yaml): prior_file.h; the robot's reach: reach.h.

#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "whirl/calibration/camera_model.h"
#include "whirl/common/pose.h"
#include "whirl/prior/detections.h"
#include "whirl/twin/action.h"

namespace whirl::prior {

enum class HandChoice { kAuto, kLeft, kRight };

/// Parameters of ExtractHumanPrior. Frame counts assume the video's frame rate (30 fps for the
/// paper's D415 recordings); the defaults below are in frames at that rate.
struct PriorOptions {
  // --- Which hand ---
  /// Hands scored below this are ignored (100DOH's demo default, `--thresh_hand 0.5`). Of several
  /// hands of one side in a frame, the highest scored is used.
  double min_hand_score = 0.5;
  /// kAuto: the side (L or R) in object contact (state 3 or 4) in the most frames; ties go to the
  /// side detected in more frames, then to R.
  HandChoice hand = HandChoice::kAuto;
  /// Of several hands of the chosen side in a frame, the one nearest (box centre) to the hand
  /// chosen in the last `track_continuity_frames` frames continues the track — the detector
  /// sometimes gives the other, idle hand the demonstrating hand's side, and it often scores
  /// higher. A nearest candidate farther than max(`min_jump_box_sizes`,
  /// `max_jump_box_sizes_per_frame` × frames since) box sizes (the larger side of the larger of
  /// the two boxes) is another hand: the frame counts as not detected. 15 frames = 0.5 s; a hand
  /// moving 1 m/s at 1.2 m crosses ~0.3 of a fist's box per frame at 30 fps, a box cut by an
  /// occluding door jumps by up to its size, and the idle hand hangs 0.5-0.9 m (4+ boxes) away.
  int track_continuity_frames = 15;
  double max_jump_box_sizes_per_frame = 1.0;
  double min_jump_box_sizes = 3.0;

  // --- Contact c_t and its segment ---
  /// A run of at most this many frames in which the hand is not detected, between two frames in
  /// which it is, is bridged: the contact signal and the 3-D position are interpolated linearly
  /// across it. Longer runs, and frames before the hand's first or after its last detection,
  /// count as no contact (c_t = 0) and have no position. 5 frames = 1/6 s.
  int max_gap_frames = 5;
  /// Savitzky-Golay filter of c_t (paper): window (odd, frames) and polynomial degree. 9 frames
  /// (0.3 s) removes single-frame and two-frame flicker while keeping the edges of a contact in
  /// place (the filter is symmetric: a clean step still crosses 0.5 at the step).
  int sg_window_frames = 9;
  int sg_order = 2;
  /// A frame is in contact when the smoothed signal exceeds this.
  double contact_threshold = 0.5;
  /// Runs in contact separated by at most this many frames below the threshold are one contact
  /// segment: a burst of flicker the filter cannot remove (say 4 wrong states in 6 frames), as a
  /// person does not let go of a handle and take it again within 0.2 s. 6 frames = 0.2 s.
  int merge_gap_frames = 6;
  /// A contact segment lasts at least this many frames; of those, the longest is the interaction
  /// (t_interaction its first frame, t_end its last; ties go to the earliest).
  int min_contact_frames = 5;

  // --- 3-D hand position from depth ---
  /// Metres per unit of the CV_16UC1 depth frames (RealSense: 0.001, millimetres).
  double depth_scale_m_per_unit = 0.001;
  /// Depths outside [min_depth_m, max_depth_m] (and 0) are invalid (as LiftOptions).
  double min_depth_m = 0.1;
  double max_depth_m = 10.0;
  /// Only the central part of the hand box is searched for depth: this fraction of its width and
  /// of its height, about the box centre. The box's edges hold background and the touched object.
  double depth_box_fraction = 0.5;
  /// The hand is the nearest surface in its box: the depths at or above this percentile (a low
  /// one, so that a few near outliers such as flying pixels are skipped) within
  /// `depth_cluster_m` of it form the hand's cluster, and the cluster's median is the hand's
  /// surface depth.
  double depth_percentile = 0.1;
  double depth_cluster_m = 0.03;
  /// Fewer valid depths than this in the central box: no measurement in that frame.
  int min_depth_pixels = 10;
  /// The camera sees the back or the side of the hand; the grasp centre (what Ψ's waypoints
  /// place) lies about this far behind that surface, added to the depth along z of C. A third-
  /// person camera beside the person (the paper's tripod) sees a fist around a handle from its
  /// side: half a hand's breadth (85 mm for men, 75 mm for women: Pheasant, "Bodyspace") plus the
  /// obliquity, ~4.5 cm; seen from its back it would be half the fist's thickness, ~2.5 cm.
  double hand_depth_offset_m = 0.045;
  /// Temporal median of the 3-D track (frames, odd) before gaps are filled: removes single-frame
  /// depth outliers (the box slipping onto the background). Next to a gap or an end the window
  /// shrinks symmetrically, so that a moving hand is not lagged.
  int position_median_frames = 5;

  // --- f_map: wrist orientation ---
  /// The approach direction is that of the track over the last `approach_distance_m` before the
  /// contact (the trajectory's pre-contact distance, docs/notation.md, "The trajectory"): from the
  /// last frame at least that far from h_interaction, searched at most `approach_max_frames` back
  /// (1 s), to t_interaction, the principal direction of the positions (a least-squares line),
  /// pointing towards h_interaction. When no position is that far the farthest one in the window
  /// starts the stretch, and when even that is closer than `min_approach_m` the neutral direction
  /// (−y of B) is used (HumanPrior::approach_from_track = false).
  double approach_distance_m = 0.10;
  int approach_max_frames = 30;
  double min_approach_m = 0.01;
  /// The yaw is wrapped into [yaw_min_rad, yaw_min_rad + 2π): the Stretch's joint_wrist_yaw
  /// lower limit, so that a yaw within its range (−1.75 .. 4.0 rad) is expressed in it.
  double yaw_min_rad = -1.75;
  /// The Stretch's heuristic (the paper's robot-specific f_map for the wrist): its gripper goes
  /// straight at the surface the handle is on, where a person's hand comes in obliquely from the
  /// side their arm is on. When true, the yaw and pitch point along −n, n the normal of the
  /// surface around h_interaction, fitted (RANSAC, then least squares on the inliers) to the depth
  /// of the frame at t_interaction within `surface_radius_m` of h_interaction, outside the hand's
  /// box grown by `surface_box_grow`. Inliers lie within `surface_inlier_m` of the plane; fewer
  /// than `surface_min_inliers`, or a normal more than `surface_max_tilt_rad` from horizontal (a
  /// worktop, not a front), and the approach direction is used
  /// (HumanPrior::orientation_from = "approach"). Only planes whose normal is within
  /// `surface_max_from_approach_rad` of the approach direction are candidates: a person reaches
  /// towards the front the handle is on, if obliquely (up to ~30° in the simulated
  /// demonstrations), and a side panel or the door's edge next to the handle is ~90° off. The
  /// refitted normal must be within it too (a front seen at a grazing angle has few pixels, and
  /// its inliers may mix with the panel's), or the approach direction is used.
  bool orientation_from_surface = true;
  double surface_max_from_approach_rad = 1.0;
  double surface_radius_m = 0.15;
  double surface_box_grow = 1.5;
  double surface_inlier_m = 0.01;
  int surface_min_inliers = 100;
  double surface_max_tilt_rad = 0.7;

  // --- f_map: gripper ---
  /// Ψ[12] = 1 (closed) when at least this fraction of the frames of the contact segment in which
  /// the hand is detected have state 3 or 4; else 0.
  double grasp_fraction = 0.5;

  /// True when the options are usable; otherwise writes the field at fault to `why`.
  bool IsValid(std::string* why) const;
};

/// One video frame of the chosen hand's track (for pictures and checks). Frames run from the
/// first to the last frame of detections.jsonl, including frames the file skips.
struct PriorTrackSample {
  int frame = 0;
  /// From detections.jsonl; interpolated for frames it skips (s).
  double t_s = 0.0;
  /// The chosen hand was detected (score >= min_hand_score) in this frame.
  bool detected = false;
  /// Its 100DOH state, -1 when not detected.
  int state = -1;
  /// Its box centre (px), NaN when not detected.
  Eigen::Vector2d centre_px{NAN, NAN};
  /// Grasp centre p_BH (m, frame B) measured from this frame's depth, NaN when not detected or no
  /// valid depth in the box.
  Eigen::Vector3d p_BH_measured{NAN, NAN, NAN};
  /// After the temporal median and gap filling; NaN where still unknown.
  Eigen::Vector3d p_BH{NAN, NAN, NAN};
  /// c_t: 1 in object contact, 0 not; interpolated across bridged gaps.
  double contact = 0.0;
  /// c_t after the Savitzky-Golay filter.
  double contact_smoothed = 0.0;
};

struct HumanPrior {
  /// Ψ (docs/notation.md, "The action Ψ"): h_interaction, h_mid, h_end, yaw, pitch, roll,
  /// gripper.
  twin::Psi psi;
  HandSide hand = HandSide::kRight;
  /// Waypoints of the grasp centre in B (m). No hand-to-gripper offset is modelled: the robot's
  /// grasp centre goes where the human's hand was (docs/prior.md).
  Eigen::Vector3d h_interaction_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d h_mid_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d h_end_B = Eigen::Vector3d::Zero();
  /// The contact segment: its first and last frame and their times (s). h_mid is the point half
  /// way along the track's arc length between them, reached at t_mid_s (interpolated).
  int frame_interaction = 0;
  int frame_end = 0;
  double t_interaction_s = 0.0;
  double t_mid_s = 0.0;
  double t_end_s = 0.0;
  /// Gripper orientation relative to neutral (rad), = Ψ[9..11].
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
  /// The unit approach direction in B the yaw and pitch come from.
  Eigen::Vector3d approach_B = -Eigen::Vector3d::UnitY();
  /// False when the track gave no approach (neutral yaw and pitch used).
  bool approach_from_track = false;
  /// The unit normal of the surface around h_interaction in B (towards the camera), NaN when none
  /// was fitted, and the inliers it was fitted to.
  Eigen::Vector3d surface_normal_B{NAN, NAN, NAN};
  int surface_inliers = 0;
  /// Where the yaw and pitch come from: "surface" (along −surface_normal_B), "approach"
  /// (approach_B) or "neutral".
  std::string orientation_from = "neutral";
  /// True when the roll comes from FrankMocap's wrist orientation (else 0).
  bool roll_from_wrist = false;
  /// Ψ[12] >= 0.5; and the fraction of the segment's detected frames with state 3 or 4.
  bool grasp = false;
  double grasp_contact_fraction = 0.0;
  std::vector<PriorTrackSample> track;
  /// What KeepWithinReach did to Ψ (h_* above stay the human's hand, what extraction measured).
  struct Reach {
    /// True when Ψ's w_mid and w_end were moved back along the track.
    bool limited = false;
    /// The joint whose range the track left first, and the track's last frame the robot follows.
    std::string joint;
    int frame_end = 0;
    double t_end_s = 0.0;
    /// The part of the contact segment's arc length the robot follows.
    double kept_arc_fraction = 1.0;
  } reach;
};

/// The depth frame of a video frame index: CV_16UC1 in units of
/// PriorOptions::depth_scale_m_per_unit, aligned to the colour camera and of its size. May throw
/// (std::invalid_argument naming the file, when there is none).
using DepthForFrame = std::function<cv::Mat(int frame)>;

/// The hand's surface depth (m, along z of C) in one depth frame: the PriorOptions heuristic
/// (central box, low percentile, nearest cluster, median). nullopt when fewer than
/// `min_depth_pixels` valid depths lie in the central box. Throws std::invalid_argument for a
/// depth image that is not CV_16UC1.
std::optional<double> HandSurfaceDepthM(const cv::Mat& depth, const std::array<double, 4>& bbox_px,
                                        const PriorOptions& options);

/// Extracts the human prior (method: docs/prior.md). `depth_for_frame` is called once for every
/// frame in which the chosen hand is detected. `camera` is the colour camera the detections and
/// the depth are in; X_BC the pose of its optical frame C in the base frame B. Throws
/// std::invalid_argument, naming the detections file when it has one, for: invalid options or
/// camera, no frames, no hand ever detected (or not the one asked for), no object contact ever,
/// no contact segment of `min_contact_frames`, a depth frame of another type or size, and no
/// valid depth in the hand box at t_interaction or t_end (nor within max_gap_frames of them); the
/// exceptions of `depth_for_frame` pass through.
HumanPrior ExtractHumanPrior(const Detections& detections, const DepthForFrame& depth_for_frame,
                             const calibration::CameraModel& camera, const Pose& X_BC,
                             const PriorOptions& options = {});

}  // namespace whirl::prior
