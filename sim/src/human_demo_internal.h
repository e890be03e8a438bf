#pragma once
/// @file The simulated human demonstration's private parts, shared by its files and included by
/// nothing else:
///   human_demo.cc      the options' checks, the public class's methods, the files written;
///   human_plan.cc      the plan: the seeds and the constructor's phases, in their order;
///   human_motion.cc    minimum-jerk profiles and paths, and where the hands and the object are
///                      at a time;
///   human_body.cc      the hand and the person as shapes, what of them is in view, rendering;
///   human_detector.cc  the simulated 100DOH detector and the simulated person segmentation.
///
/// The method and the source of every number: docs/simulated-kitchen.md.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "whirl/common/pose.h"
#include "whirl/prior/detections.h"
#include "whirl/sim/human_demo.h"
#include "whirl/sim/rgbd_camera.h"
#include "whirl/sim/task.h"
#include "whirl/twin/robot_model.h"
#include "whirl/twin/shape_renderer.h"

namespace whirl::sim::internal {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

inline const Vector3d kUp_W = Vector3d::UnitZ();

// Internal labels of the forearms, so that a hand's box is its hand's pixels only; the label
// images handed out carry kLabelHand / kLabelOtherHand for them.
constexpr std::uint16_t kLabelForearmInternal = 0xFF06;
constexpr std::uint16_t kLabelOtherForearmInternal = 0xFF07;

// --- Seeds: every draw is a function of (seed, stream, index) (human_plan.cc). ---
std::uint64_t StreamSeed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index);
enum : std::uint64_t {
  kStreamMotion = 1,      // the person, the path, the timing (per demonstration)
  kStreamDetectorDemo,    // contact lags, FrankMocap biases (per demonstration)
  kStreamCalibration,     // the calibration error of calibration.yaml
  kStreamCamera,          // per frame: the D415's noise
  kStreamDetectorFrame,   // per frame: the detector's noise
  kStreamPerson,          // the person's build and clothes (per demonstration)
  kStreamSegmenterFrame,  // per frame: the person segmentation's noise
};

// --- Minimum-jerk profiles (Flash and Hogan 1985) (human_motion.cc). ---
double MinJerk(double s);

// A quintic p(t) = sum c_k t^k, t in [0, T].
struct Quintic {
  Eigen::Matrix<double, 6, 3> c = Eigen::Matrix<double, 6, 3>::Zero();
  Vector3d At(double t) const {
    Vector3d p = Vector3d::Zero();
    for (int k = 5; k >= 0; --k) p = p * t + c.row(k).transpose();
    return p;
  }
};

// The quintic with given position, velocity and acceleration at both ends.
Quintic QuinticHermite(const Vector3d& p0, const Vector3d& v0, const Vector3d& p1,
                       const Vector3d& v1, double T);

// Flash and Hogan's minimum-jerk path through a via point: two quintics, from rest at p0 to
// `via` at t_via and on to p1, reached at T with velocity v1 and no acceleration, joined with
// continuous derivatives up to the fourth (the optimality condition at a via point).
struct ViaPath {
  Quintic first, second;
  double t_via = 0.0;
  Vector3d At(double t) const { return t <= t_via ? first.At(t) : second.At(t - t_via); }
};

ViaPath SolveViaPath(const Vector3d& p0, const Vector3d& via, const Vector3d& p1,
                     const Vector3d& v1, double t_via, double T);

Matrix3d Slerp(const Matrix3d& R0, const Matrix3d& R1, double s);

// --- The hand: a fist on a forearm (anthropometry: docs/simulated-kitchen.md). ---
// In the MANO wrist frame H, origin at the grasp centre: fingers (wrist -> knuckles) along x,
// palm normal along y (towards what the palm holds), knuckle line along z.
struct HandModel {
  twin::CollisionShape fist, forearm;
  double scale = 1.0;                   // breadth / 8.5 cm
  Vector3d elbow_H = Vector3d::Zero();  // the forearm's far end, where the upper arm starts
};

HandModel MakeHandModel(double breadth_m);  // human_body.cc

// Pixel extent of one label in a label image.
struct PixelBox {
  int count = 0;
  int u0 = std::numeric_limits<int>::max(), v0 = std::numeric_limits<int>::max();
  int u1 = -1, v1 = -1;
  void Add(int u, int v) {
    ++count;
    u0 = std::min(u0, u);
    v0 = std::min(v0, v);
    u1 = std::max(u1, u);
    v1 = std::max(v1, v);
  }
  // [x1, y1, x2, y2] (px) around the pixels (OpenCV's convention: pixel centres at integers).
  std::array<double, 4> Box() const { return {u0 - 0.5, v0 - 0.5, u1 + 0.5, v1 + 0.5}; }
};

struct Observation {
  PixelBox hand[2];  // the demonstrating hand's fist, the other hand's
  PixelBox object;   // the task's moving part and its handle
};

// The demonstrating hand and the other one at one instant.
struct BodyState {
  Pose X_WH = Pose::Identity();
  Pose X_WH_other = Pose::Identity();
  double q = 0.0;
  // Where the person is, from where they stand for the action (walking in or out; else zero).
  Vector3d offset_W = Vector3d::Zero();
};

// The person's build and clothes: proportions of the stature H (Drillis and Contini 1966, as
// tabulated in Winter, Biomechanics and Motor Control of Human Movement, fig. 4.1): shoulder
// 0.818 H, hip joint 0.530 H, chin 0.870 H (the head 0.130 H).
struct PersonModel {
  double stature_m = 1.7;
  double hip_height_m = 0.9;
  cv::Vec3b shirt_bgr{120, 60, 40}, trousers_bgr{60, 50, 40};
};

// Per frame, precomputed.
struct FrameState {
  BodyState body;
  bool contact = false;
  bool in_view[2] = {false, false};
};

// --- What the constructor's phases hand on to each other (human_plan.cc). ---

// Every draw of the motion (kStreamMotion), drawn at once in a fixed order.
struct MotionDraws {
  double breadth_m = 0.0;
  double u_offset = 0.0;
  double displacement_drawn = 0.0;
  double standoff_m = 0.0, shoulder_height_m = 0.0;
  double u_lateral = 0.0;
  double approach_yaw = 0.0, approach_pitch = 0.0;
  double via_fraction = 0.0, via_up_m = 0.0, via_out_m = 0.0;
  double withdraw_m = 0.0;
  double walk_in_speed = 0.0, walk_out_speed = 0.0;
  // Reach, approach, dwell, move, dwell, withdraw, return (s), before any compression.
  std::array<double, 7> T{};
  double start_fraction = 0.0;
};

// The handle where the person takes it, and the front it is on.
struct Stance {
  Pose X_WL0 = Pose::Identity();       // the handle link at the start
  Vector3d G0 = Vector3d::Zero();      // the grasp centre at the start
  Vector3d n_out0 = Vector3d::Zero();  // the front's outward normal at the start
  Vector3d n_h = Vector3d::Zero();     // the same, horizontal
};

// The path's two points before the handle: the via point and where the final approach starts.
struct ReachPoints {
  Vector3d pre_W = Vector3d::Zero();
  Vector3d via_W = Vector3d::Zero();
};

}  // namespace whirl::sim::internal

namespace whirl::sim {

// --- The plan: everything drawn once per demonstration. ---

struct SimulatedHumanDemo::Plan {
  Task task;
  SimHumanOptions options;
  std::string hand;
  std::uint64_t seed = 0;
  // The seed of every stream: `seed` and the task's name, so that the demonstrations of two
  // tasks with the same seed are independent.
  std::uint64_t stream_seed = 0;
  double fps = 30.0;
  int num_frames = 0;
  Pose X_WC, X_CW;
  SimulatedRgbdCamera camera;
  // The image in normalized coordinates (x/z, y/z): min x, max x, min y, max y.
  Eigen::Vector4d view_bounds;

  // The hand and the person.
  internal::HandModel hand_model;
  internal::PersonModel person;
  double lat_sign = 1.0;       // +1: the right hand, on the person's right
  Eigen::Vector3d right_W;     // the person's right (horizontal)
  Eigen::Vector3d facing_W;    // where the person faces (horizontal, towards the front)
  Eigen::Vector3d medial_W;    // from the demonstrating shoulder towards the other
  Eigen::Vector3d shoulder_W;  // the demonstrating arm's shoulder while standing
  Eigen::Vector3d shoulder_other_W;
  Eigen::Vector3d rest_W, rest_other_W;  // grasp centres of the hands hanging at the sides
  Eigen::Matrix3d R_rest, R_rest_other;
  Eigen::Vector3d walk_W;  // where the person is at the start and end, from the standing place

  // The handle.
  Eigen::Vector3d grasp_H = Eigen::Vector3d::Zero();  // the grasp centre in the handle link
  Eigen::Vector3d bar_axis_H = Eigen::Vector3d::UnitX();
  double knuckle_sign = 1.0;
  bool bar = true;

  // The motion.
  double q_start = 0.0, q_end = 0.0;
  Eigen::Vector3d approach_W;  // unit, the direction the hand comes from (out of the front)
  internal::ViaPath reach;
  internal::Quintic approach;
  Eigen::Vector3d withdraw_W;  // the withdrawal displacement
  // Phase boundaries (s): walk in, reach, approach, dwell, move, dwell, withdraw, return, walk out.
  std::array<double, 10> t{};

  // The true contact (frames), and the detector's lags and FrankMocap's biases.
  int frame_interaction = 0, frame_end = 0;
  int lag_on = 0, lag_off = 0;
  std::array<Eigen::Vector3d, 2> wrist_bias{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};

  std::vector<internal::FrameState> frames;

  Plan(const Task& task_in, const SimHumanOptions& options_in, const Pose& X_WC_in)
      : task(task_in),
        options(options_in),
        X_WC(X_WC_in),
        X_CW(X_WC_in.inverse()),
        camera(task_in.camera, X_WC_in) {}

  // The constructor's phases, in their order (human_plan.cc). `where` names the task file in
  // what they throw.
  double ReadSettings(const std::string& where);  // returns the duration (s)
  void FindGrip(double breadth_m, double u_offset, const std::string& where);
  void PlanObjectMotion(const twin::Joint& joint, double displacement_drawn,
                        const std::string& where);
  internal::Stance PlacePerson(const twin::Joint& joint, const internal::MotionDraws& draws,
                               const std::string& where);
  void DrawBuild(double shoulder_height_m);
  void ChooseKnuckleSign();
  internal::ReachPoints PlanPath(const internal::Stance& stance,
                                 const internal::MotionDraws& draws);
  void ChooseWalk(const Eigen::Vector3d& n_h, const std::string& where);
  void PlanTiming(const internal::MotionDraws& draws, double duration, const std::string& where);
  void FitPath(const Eigen::Vector3d& G0, const internal::ReachPoints& points);
  void PlanFrames(const std::string& where);
  void DrawDetectorBiases();
  HumanDemoTruth Truth(const Pose& X_WL0) const;
  void FindMidPath(const Pose& X_BW, HumanDemoTruth& out) const;
  Pose WrittenCalibration() const;

  // Where the hands and the object are at a time (human_motion.cc).
  Pose GraspFrame_W(double q) const;
  Eigen::Vector3d WalkOffset(double time) const;
  double ObjectAt(double time) const;
  internal::BodyState BodyAt(double time) const;

  // The shapes, what is in view, rendering (human_body.cc).
  std::vector<twin::RenderShape> HandShapes(const Pose& X_WH, bool other) const;
  std::vector<twin::RenderShape> PersonShapes(const internal::BodyState& b) const;
  bool MayBeInView(const Pose& X_WH) const;
  bool AnyMayBeInView(const std::vector<twin::RenderShape>& shapes) const;
  double FistAreaPx(const Pose& X_WH) const;
  std::vector<twin::RenderShape> KitchenShapes(double q) const;
  RgbdFrame Render(int frame) const;

  // The simulated detector and segmentation (human_detector.cc).
  prior::DetectionFrame Detect(int frame, const internal::Observation* seen) const;
  cv::Mat SegmentPerson(int frame, const cv::Mat& person) const;
};

}  // namespace whirl::sim
