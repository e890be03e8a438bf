#pragma once
/// @file A simulated human demonstration of a task (docs/simulated-kitchen.md, "Human
/// demonstrations"): a person of simple shapes (a fist-sized box on a forearm; a body of boxes,
/// cylinders and a sphere) walks up, reaches for the task's handle along a human-like path
/// (minimum-jerk reach through a via point, a slower final approach), grasps it somewhere along
/// the bar, moves the object as far as people do, lets go and walks away. The task's camera records colour and depth (SimulatedRgbdCamera, D415
/// noise); a simulated 100DOH hand-object detector turns each frame into a `detections.jsonl`
/// line (box noise, missed frames, contact-state flicker and lag, left/right confusion, the other
/// hand idle in view, FrankMocap's wrist rotation with its error) and a simulated Mask R-CNN a
/// person mask; the truth is kept apart.
///
/// Frames: W the kitchen world, B the robot base (where the robot will stand; the robot is not
/// in the picture during the demonstration), C the camera. The hand's grasp centre is the point
/// the closed fist holds: on the bar's (knob's) centre line.
///
/// Every random draw comes from `seed`, the task's name and, for per-frame noise, the frame
/// index, so rendering a frame on its own (Frame) gives exactly what WriteSimHumanDemo writes for
/// it, and two tasks' demonstrations with the same seed are independent.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "whirl/prior/detections.h"
#include "whirl/sim/kitchen_view.h"
#include "whirl/sim/rgbd_camera.h"
#include "whirl/sim/task.h"

namespace whirl::sim {

/// The simulated person segmentation (the paper's human masks: an instance segmentation model,
/// Detectron2's Mask R-CNN, He et al. 2017): per frame, the person's pixels (body, arms, hands)
/// through a detector box with the box noise below and Mask R-CNN's RoI mask head, which
/// predicts a `mask_resolution`² soft mask inside the box that is scaled back to the box and
/// thresholded at 0.5 (coarse boundaries, thin parts lost or thickened). Sources of each default:
/// docs/simulated-kitchen.md, "The person's mask".
struct SimSegmenterOptions {
  /// Write a mask per frame (HumanDemoFrame::person_mask, masks/%06d.png).
  bool enabled = true;
  int mask_resolution = 28;
  double box_noise_fraction = 0.05;
  /// The person is missed (an empty mask) with this probability per frame, and always when
  /// fewer than `min_pixels` of them are visible.
  double miss_probability = 0.02;
  int min_pixels = 50;

  bool IsValid(std::string* why) const;
};

/// The simulated 100DOH detector and FrankMocap (sources of each default:
/// docs/simulated-kitchen.md, "The detector and FrankMocap").
struct SimDetectorOptions {
  /// Each box edge moves by N(0, sigma) with sigma = this fraction of the box's size.
  double box_noise_fraction = 0.05;
  /// A visible hand is missed with this probability per frame; a hand with less than
  /// `min_visible_fraction` of its pixels visible is always missed.
  double miss_probability = 0.05;
  double min_visible_fraction = 0.25;
  /// Per frame, the contact state is wrong with this probability (in contact reported 0 or 1,
  /// out of contact within 20 cm of the handle reported 3 or 4; the other hand reported 1, self
  /// contact). Farther from the handle the state is always right (0).
  double state_flicker = 0.15;
  /// The detector's contact onset and release lag the truth by up to this many frames (uniform,
  /// drawn once per demonstration).
  int contact_lag_frames = 3;
  /// The hand's side is reported wrong with this probability per frame.
  double side_error = 0.03;
  /// FrankMocap's wrist rotation: written when true, with an error rotation whose axis-angle
  /// components are N(0, sigma) per frame, plus a per-demonstration bias of the same sigma.
  bool wrist_rotation = true;
  double wrist_noise_rad = 0.2;
  /// The other hand, idle at the person's side (state 0), when it is in the picture.
  bool other_hand = true;

  bool IsValid(std::string* why) const;
};

struct SimHumanOptions {
  /// Seed of every random draw (with the task's name); by default the task's `demo.seed`.
  std::optional<std::uint64_t> seed;
  /// Video frame rate (Hz); the D415 records at 30.
  double fps = 30.0;
  /// Hand "R" or "L"; by default the task's `demo.hand`.
  std::optional<std::string> hand;
  /// The demonstration's length (s), by default the task's `demo.duration_s`; the action takes
  /// about 6-9 s of it, the person is out of the picture before and after.
  std::optional<double> duration_s;
  SimDetectorOptions detector;
  /// Render the person's body (torso, neck, head, legs, upper arms; kLabelPerson) and not only
  /// the hands on their forearms. Off: two hands on forearms in the air (when the body was added:
  /// docs/simulated-kitchen.md, "The hand").
  bool body = true;
  SimSegmenterOptions segmenter;
  /// The calibration.yaml written beside the video is the true X_BC moved by an error drawn from
  /// N(0, sigma) per axis: whirl's calibration accuracy (docs/calibration.md: 1.4-2.4 mm and
  /// 0.05 deg median). Zero writes the truth.
  double calibration_error_m = 0.002;
  double calibration_error_rad = 0.001;
  /// Colour/depth noise of the camera. Each frame's noise is seeded from `seed`, this `seed`
  /// and the frame index.
  RgbdOptions camera;

  bool IsValid(std::string* why) const;
};

/// The truth of one demonstration, in B.
struct HumanDemoTruth {
  std::string hand = "R";
  std::uint64_t seed = 0;
  double fps = 30.0;
  int num_frames = 0;
  /// The true contact: from the first frame the fist holds the handle to the last.
  int frame_interaction = 0;
  int frame_end = 0;
  double t_interaction_s = 0.0;
  double t_mid_s = 0.0;
  double t_end_s = 0.0;
  /// The grasp centre at t_interaction, half way along its path (arc length) and at t_end (m, B).
  Eigen::Vector3d h_interaction_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d h_mid_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d h_end_B = Eigen::Vector3d::Zero();
  /// Where along the handle the fist took it: offset from the handle's grasp point (m, B).
  Eigen::Vector3d grasp_offset_B = Eigen::Vector3d::Zero();
  /// The object joint at the start and when the hand lets go (m or rad).
  double object_start = 0.0;
  double object_end = 0.0;
  /// The knuckle line (the bar's axis for a bar) in B, unit, and the hand's rotation R_BH (MANO
  /// wrist frame: fingers x, palm normal y, knuckle line z) at t_interaction.
  Eigen::Vector3d knuckle_axis_B = Eigen::Vector3d::UnitX();
  Eigen::Matrix3d R_BH_interaction = Eigen::Matrix3d::Identity();
  /// Per frame: the grasp centre (m, B), the object joint, in true contact, and whether the
  /// demonstrating hand (fist or forearm) may be in the image (conservative: the bounding
  /// corners of its shapes overlap the image; a frame with neither hand so is not rendered by
  /// Frame(i, false)).
  std::vector<Eigen::Vector3d> p_BG;
  std::vector<double> object_q;
  std::vector<bool> in_contact;
  std::vector<bool> in_view;
  /// The camera's true pose and the one written to calibration.yaml (with the calibration error).
  Pose X_BC_true = Pose::Identity();
  Pose X_BC_written = Pose::Identity();
};

/// One frame of the demonstration.
struct HumanDemoFrame {
  int frame = 0;
  double t_s = 0.0;
  /// Empty (no images) when Frame was asked not to render a frame without the hand in view.
  RgbdFrame rgbd;
  /// The simulated detector's output for this frame (its detections.jsonl line:
  /// prior::DetectionsJsonLine); `line` is the frame's line in the demonstration's file.
  prior::DetectionFrame detections;
  /// The simulated segmentation's person mask (CV_8UC1, 255 on the person), empty when the
  /// frame is not rendered or the segmenter is off.
  cv::Mat person_mask;
};

class SimulatedHumanDemo {
 public:
  /// Plans the motion. Throws std::invalid_argument naming the task file for invalid options, a
  /// handle the hand cannot reach, an object that cannot move as the goal asks, or a duration
  /// too short for the motion (it is compressed by at most half).
  SimulatedHumanDemo(const Task& task, const SimHumanOptions& options = {});
  ~SimulatedHumanDemo();
  SimulatedHumanDemo(SimulatedHumanDemo&&) noexcept;
  SimulatedHumanDemo& operator=(SimulatedHumanDemo&&) noexcept;

  const HumanDemoTruth& truth() const { return truth_; }
  int num_frames() const { return truth_.num_frames; }
  /// Renders frame `frame` (and runs the detector on it). With `render_out_of_view` false, a
  /// frame in which no part of either hand is in the image is not rendered (rgbd left empty; its
  /// detections line has no hands), which is what a study needs. Throws std::invalid_argument
  /// for a frame outside 0..num_frames() - 1.
  HumanDemoFrame Frame(int frame, bool render_out_of_view = true) const;
  /// The camera model and the calibration (X_BC_written) to write beside the video.
  const calibration::CameraModel& camera() const;

 private:
  struct Plan;
  std::unique_ptr<const Plan> plan_;
  HumanDemoTruth truth_;
};

/// Writes a demonstration into `dir`: frames/%06d.png (colour), depth/%06d.png (uint16 mm),
/// labels/%06d.png (uint16 body labels, the kLabel* of kitchen_view.h), masks/%06d.png (the simulated
/// segmentation's person mask, 8-bit, 255 on the person; when the segmenter is on), detections.jsonl, camera.yaml,
/// calibration.yaml (X_BC with the calibration error; X_MT identity, stddev from the options),
/// ground_truth.yaml (the HumanDemoTruth without per-frame arrays) and ground_truth_track.csv
/// (per frame). Every frame is rendered. Calls `progress(done, total)` per frame when given.
/// Throws std::runtime_error naming a file that cannot be written.
HumanDemoTruth WriteSimHumanDemo(const Task& task, const SimHumanOptions& options,
                                 const std::filesystem::path& dir,
                                 const std::function<void(int, int)>& progress = {});

}  // namespace whirl::sim
