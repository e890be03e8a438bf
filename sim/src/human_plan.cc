// The plan of a simulated human demonstration: the seeds, and the constructor of
// SimulatedHumanDemo, a sequence of phases (SimulatedHumanDemo::Plan), each below in its order.
// Every random draw of the motion is made at once, first, in a fixed order (DrawMotion); the
// person's clothes, the detector's lags and biases and the calibration error come from streams of
// their own.
// The method and the source of every number: docs/simulated-kitchen.md.

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "human_demo_internal.h"
#include "whirl/common/pose.h"
#include "whirl/common/split_mix.h"
#include "whirl/sim/kitchen_view.h"

namespace whirl::sim {
namespace internal {

// --- Seeds: every draw is a function of (seed, stream, index). ---
std::uint64_t StreamSeed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  return SplitMix(SplitMix(SplitMix(seed) ^ SplitMix(stream)) ^ index);
}

}  // namespace internal

using namespace internal;

namespace {

// FNV-1a: a hash of a name that is the same on every platform (std::hash is not).
std::uint64_t NameHash(const std::string& name) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (unsigned char c : name) h = (h ^ c) * 0x100000001B3ULL;
  return h;
}

std::string Fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", x);
  return buf;
}

// The normalized-coordinate extent (x/z, y/z) of every pixel of the image, a pixel wider.
Eigen::Vector4d ViewBounds(const calibration::CameraModel& camera) {
  Eigen::Vector4d b(1e9, -1e9, 1e9, -1e9);
  auto add = [&](double u, double v) {
    const auto n = camera.PixelToNormalized(Vector2d(u, v));
    if (!n) return;
    b[0] = std::min(b[0], n->x());
    b[1] = std::max(b[1], n->x());
    b[2] = std::min(b[2], n->y());
    b[3] = std::max(b[3], n->y());
  };
  const double W = camera.width_px, H = camera.height_px;
  for (double u = -0.5; u <= W - 0.5; u += 1.0) {
    add(u, -0.5);
    add(u, H - 0.5);
  }
  for (double v = -0.5; v <= H - 0.5; v += 1.0) {
    add(-0.5, v);
    add(W - 0.5, v);
  }
  for (double v = 0; v < H; v += 8) {
    for (double u = 0; u < W; u += 8) add(u, v);
  }
  b += Eigen::Vector4d(-1.0 / camera.fx_px, 1.0 / camera.fx_px, -1.0 / camera.fy_px,
                       1.0 / camera.fy_px);
  return b;
}

// Half extents of a shape along its own axes.
Vector3d HalfExtents(const twin::CollisionShape& s) {
  switch (s.kind) {
    case twin::CollisionShape::Kind::kBox:
      return s.size / 2;
    case twin::CollisionShape::Kind::kCylinder:
      return Vector3d(s.size.x(), s.size.x(), s.size.y() / 2);
    case twin::CollisionShape::Kind::kSphere:
      return Vector3d::Constant(s.size.x());
    case twin::CollisionShape::Kind::kConvexHull: {
      Vector3d h = Vector3d::Zero();
      for (const Vector3d& v : s.hull_vertices) h = h.cwiseMax(v.cwiseAbs());
      return h;
    }
  }
  return Vector3d::Zero();
}

// --- Every draw of the motion, in a fixed order. ---
MotionDraws DrawMotion(const Task& task, std::uint64_t stream_seed) {
  std::mt19937_64 rng(StreamSeed(stream_seed, kStreamMotion, 0));
  auto U = [&rng](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto N = [&rng](double sigma, double clip) {
    return std::clamp(sigma * std::normal_distribution<double>(0.0, 1.0)(rng), -clip, clip);
  };
  const double deg = M_PI / 180.0;
  MotionDraws m;
  m.breadth_m = U(0.075, 0.090);
  m.u_offset = U(-1.0, 1.0);
  m.displacement_drawn = task.type == TaskType::kDrawer ? U(0.18, 0.28)
                         : task.type == TaskType::kDoor ? U(0.8, 1.3)
                                                        : U(0.9, 1.3);
  m.standoff_m = U(0.30, 0.40);
  m.shoulder_height_m = U(1.30, 1.45);
  m.u_lateral = U(0.0, 1.0);
  m.approach_yaw = N(8.0 * deg, 20.0 * deg);
  m.approach_pitch = N(8.0 * deg, 20.0 * deg);
  m.via_fraction = U(0.4, 0.6);
  m.via_up_m = U(0.04, 0.10);
  m.via_out_m = U(0.03, 0.08);
  m.withdraw_m = U(0.12, 0.18);
  m.walk_in_speed = U(0.7, 1.0);
  m.walk_out_speed = U(0.7, 1.0);
  m.T = {U(0.9, 1.4),
         U(0.5, 0.8),
         U(0.3, 0.6),
         task.type == TaskType::kDrawer ? U(1.0, 1.8)
         : task.type == TaskType::kDoor ? U(1.2, 2.0)
                                        : U(1.4, 2.2),
         U(0.3, 0.6),
         U(0.5, 0.8),
         U(0.8, 1.3)};
  m.start_fraction = U(0.3, 0.7);
  return m;
}

}  // namespace

SimulatedHumanDemo::SimulatedHumanDemo(const Task& task, const SimHumanOptions& options) {
  const std::string where = task.file.string();
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(where + ": simulated human: " + why);
  auto plan = std::make_unique<Plan>(task, options, task.X_WB * task.X_BC);
  Plan& p = *plan;
  const double duration = p.ReadSettings(where);
  const twin::RobotModel& kitchen = p.task.kitchen;
  const twin::Joint& joint = kitchen.joints()[kitchen.JointIndex(p.task.object_joint)];
  const MotionDraws draws = DrawMotion(p.task, p.stream_seed);
  p.FindGrip(draws.breadth_m, draws.u_offset, where);
  p.PlanObjectMotion(joint, draws.displacement_drawn, where);
  const Stance stance = p.PlacePerson(joint, draws, where);
  p.DrawBuild(draws.shoulder_height_m);
  p.ChooseKnuckleSign();
  const ReachPoints points = p.PlanPath(stance, draws);
  p.ChooseWalk(stance.n_h, where);
  p.PlanTiming(draws, duration, where);
  p.FitPath(stance.G0, points);
  p.PlanFrames(where);
  p.DrawDetectorBiases();
  truth_ = p.Truth(stance.X_WL0);
  plan_ = std::move(plan);
}

// The hand, the seeds, the frame rate and the number of frames, the image's extent.
double SimulatedHumanDemo::Plan::ReadSettings(const std::string& where) {
  hand = options.hand.value_or(task.demo.hand);
  if (hand != "R" && hand != "L") {
    throw std::invalid_argument(where + ": field 'demo.hand': \"" + hand + "\" is not R or L");
  }
  seed = options.seed.value_or(task.demo.seed);
  stream_seed = SplitMix(seed) ^ NameHash(task.name);
  fps = options.fps;
  const double duration = options.duration_s.value_or(task.demo.duration_s);
  num_frames = std::max(1, static_cast<int>(std::lround(duration * fps)));
  view_bounds = ViewBounds(task.camera);
  return duration;
}

// --- The handle: the shape at the grasp point, a bar (one long axis) or a knob. ---
void SimulatedHumanDemo::Plan::FindGrip(double breadth_m, double u_offset,
                                        const std::string& where) {
  const twin::RobotModel& kitchen = task.kitchen;
  const int handle = kitchen.LinkIndex(task.handle_link);
  const twin::Link& handle_link = kitchen.links()[handle];
  const twin::CollisionShape* grip = nullptr;
  double grip_volume = -1.0;
  for (const twin::CollisionShape& s : handle_link.collisions) {
    const Vector3d h = HalfExtents(s);
    const Vector3d o_S = s.X_LS.inverse() * Vector3d::Zero();
    const bool holds = (o_S.cwiseAbs() - h).maxCoeff() <= 0.005;
    if (holds && h.prod() > grip_volume) {
      grip = &s;
      grip_volume = h.prod();
    }
  }
  if (grip == nullptr) {
    throw std::invalid_argument(where + ": handle link '" + task.handle_link +
                                "' has no collision shape at its origin for a hand to hold");
  }
  double free_half_m = 0.0;
  {
    const Vector3d h = HalfExtents(*grip);
    int longest = 0;
    h.maxCoeff(&longest);
    Vector3d rest = h;
    rest[longest] = 0.0;
    bar = h[longest] > 2.0 * rest.maxCoeff();
    bar_axis_H = bar ? Vector3d(grip->X_LS.linear().col(longest)) : Vector3d::UnitX();
    free_half_m = bar ? h[longest] : 0.0;
    for (const twin::CollisionShape& s : handle_link.collisions) {
      if (&s == grip) continue;
      const double c = s.X_LS.translation().dot(bar_axis_H);
      const Vector3d hs = HalfExtents(s);
      double extent = 0.0;
      for (int i = 0; i < 3; ++i)
        extent += std::abs(s.X_LS.linear().col(i).dot(bar_axis_H)) * hs[i];
      if (std::abs(c) > extent) free_half_m = std::min(free_half_m, std::abs(c) - extent);
    }
  }
  hand_model = MakeHandModel(breadth_m);
  const double max_offset_m =
      bar ? std::clamp(free_half_m - 0.5 * breadth_m - 0.005, 0.0, 0.05) : 0.0;
  grasp_H = max_offset_m * u_offset * bar_axis_H;
}

// --- How far the object moves: as people do, beyond the success criterion, within limits. ---
void SimulatedHumanDemo::Plan::PlanObjectMotion(const twin::Joint& joint, double displacement_drawn,
                                                const std::string& where) {
  q_start = task.object_start;
  const double d_min = task.success.joint_displacement_min;
  const double displacement = std::max(displacement_drawn, 1.15 * d_min);
  q_end = task.goal == TaskGoal::kOpen
              ? std::min(q_start + displacement, joint.upper - 0.01 * (joint.upper - joint.lower))
              : std::max(q_start - displacement, joint.lower);
  if (std::abs(q_end - q_start) < d_min) {
    throw std::invalid_argument(where + ": object joint '" + joint.name + "' cannot move " +
                                Fmt(d_min) + " from " + Fmt(q_start) +
                                " towards the goal within its limits [" + Fmt(joint.lower) + ", " +
                                Fmt(joint.upper) + "]");
  }
}

// --- The person: standing in front of the handle, out of the way of what moves. ---
Stance SimulatedHumanDemo::Plan::PlacePerson(const twin::Joint& joint, const MotionDraws& draws,
                                             const std::string& where) {
  const double standoff_m = draws.standoff_m, shoulder_height_m = draws.shoulder_height_m;
  const double u_lateral = draws.u_lateral;
  const twin::RobotModel& kitchen = task.kitchen;
  const Pose X_WL0 = HandlePose_W(task, q_start);
  const Vector3d G0 = X_WL0 * grasp_H;
  const Vector3d n_out0 = X_WL0.linear() * Vector3d::UnitY();
  if (std::abs(n_out0.dot(kUp_W)) > 0.9) {
    throw std::invalid_argument(
        where + ": handle link '" + task.handle_link +
        "': its +y (the front's outward normal) is not horizontal; a standing "
        "person cannot reach it from the front");
  }
  if (G0.z() < 0.15 || G0.z() > 1.9) {
    throw std::invalid_argument(where + ": the handle is " + Fmt(G0.z()) +
                                " m above the floor; a standing person reaches 0.15-1.9 m");
  }
  const Vector3d n_h = (n_out0 - n_out0.dot(kUp_W) * kUp_W).normalized();
  right_W = (-n_h).cross(kUp_W);
  lat_sign = hand == "R" ? 1.0 : -1.0;
  double come_out_m = 0.0;
  for (int k = 0; k <= 40; ++k) {
    const double q = q_start + (q_end - q_start) * k / 40.0;
    come_out_m = std::max(come_out_m, (HandlePose_W(task, q) * grasp_H - G0).dot(n_h));
  }
  Vector3d lateral = right_W * (0.16 * u_lateral - 0.08);
  if (task.type == TaskType::kDoor) {
    // Beside the door's swing, on its free edge's side.
    const std::vector<Pose> X_WL = kitchen.ForwardKinematics(KitchenPositions(task, q_start));
    const Vector3d axis_point = X_WL[joint.parent_link] * joint.X_PJ.translation();
    Vector3d free = G0 - axis_point;
    free -= free.dot(n_h) * n_h + free.dot(kUp_W) * kUp_W;
    if (free.norm() > 1e-6) lateral = free.normalized() * (0.20 + 0.10 * u_lateral);
  }
  shoulder_W = G0 + n_h * (come_out_m + standoff_m) + lateral;
  shoulder_W.z() = shoulder_height_m;
  const Vector3d medial = -lat_sign * right_W;
  rest_W = shoulder_W - 0.05 * medial - 0.64 * kUp_W;
  R_rest.col(0) = -kUp_W;
  R_rest.col(1) = medial;
  R_rest.col(2) = (-kUp_W).cross(medial);
  const Vector3d shoulder_other = shoulder_W + 0.38 * medial;
  shoulder_other_W = shoulder_other;
  medial_W = medial;
  facing_W = -n_h;
  rest_other_W = shoulder_other + 0.05 * medial - 0.64 * kUp_W;
  R_rest_other.col(0) = -kUp_W;
  R_rest_other.col(1) = -medial;
  R_rest_other.col(2) = (-kUp_W).cross(-medial);
  return {X_WL0, G0, n_out0, n_h};
}

// The build from the shoulder height; clothes from a few common colours (an assumption).
void SimulatedHumanDemo::Plan::DrawBuild(double shoulder_height_m) {
  std::mt19937_64 build(StreamSeed(stream_seed, kStreamPerson, 0));
  person.stature_m = shoulder_height_m / 0.818;
  person.hip_height_m = 0.530 * person.stature_m;
  static const cv::Vec3b kShirts[] = {{150, 90, 40},   {60, 60, 160},  {70, 120, 60},
                                      {200, 200, 200}, {50, 50, 50},   {40, 130, 190},
                                      {120, 80, 110},  {170, 150, 120}};
  static const cv::Vec3b kTrousers[] = {
      {90, 60, 40}, {40, 40, 40}, {110, 120, 130}, {70, 100, 120}, {60, 80, 60}};
  person.shirt_bgr = kShirts[std::uniform_int_distribution<int>(0, 7)(build)];
  person.trousers_bgr = kTrousers[std::uniform_int_distribution<int>(0, 4)(build)];
}

// The knuckle line along the bar, the palm on it: down on a horizontal bar (an overhand
// grip), towards the body's midline on a vertical one (thumb up).
void SimulatedHumanDemo::Plan::ChooseKnuckleSign() {
  const Matrix3d R = GraspFrame_W(q_start).linear();
  const bool vertical = std::abs(R.col(2).dot(kUp_W)) > 0.7;
  const bool flip = vertical ? R.col(1).dot(medial_W) < 0.0 : R.col(1).dot(kUp_W) > 0.0;
  knuckle_sign = flip ? -1.0 : 1.0;
}

// --- The path: reach through a via point, the final approach, the withdrawal. ---
ReachPoints SimulatedHumanDemo::Plan::PlanPath(const Stance& stance, const MotionDraws& draws) {
  const Vector3d &G0 = stance.G0, &n_out0 = stance.n_out0, &n_h = stance.n_h;
  const double approach_yaw = draws.approach_yaw, approach_pitch = draws.approach_pitch;
  const double via_fraction = draws.via_fraction, via_up_m = draws.via_up_m,
               via_out_m = draws.via_out_m;
  const double withdraw_m = draws.withdraw_m;
  approach_W =
      (Eigen::AngleAxisd(approach_yaw, kUp_W) * Eigen::AngleAxisd(approach_pitch, right_W) * n_out0)
          .normalized();
  const Vector3d pre_W = G0 + 0.10 * approach_W;
  const Vector3d via_W =
      rest_W + via_fraction * (pre_W - rest_W) + via_up_m * kUp_W + via_out_m * n_h;
  {
    const Vector3d G_end = GraspFrame_W(q_end).translation();
    const Vector3d n_end = HandlePose_W(task, q_end).linear() * Vector3d::UnitY();
    withdraw_W = withdraw_m * (n_end + (shoulder_W - G_end).normalized()).normalized();
  }
  return {pre_W, via_W};
}

// --- Where the person comes from: the nearest place out of the picture. ---
void SimulatedHumanDemo::Plan::ChooseWalk(const Vector3d& n_h, const std::string& where) {
  const Vector3d candidates[] = {right_W, -right_W, n_h, (right_W + n_h).normalized(),
                                 (n_h - right_W).normalized()};
  double best = std::numeric_limits<double>::infinity();
  for (const Vector3d& dir : candidates) {
    for (double d = 0.5; d <= 6.0 && d < best; d += 0.25) {
      Pose X_act(R_rest), X_other(R_rest_other);
      X_act.translation() = rest_W + d * dir;
      X_other.translation() = rest_other_W + d * dir;
      BodyState away;
      away.X_WH = X_act;
      away.X_WH_other = X_other;
      away.offset_W = d * dir;
      if (!MayBeInView(X_act) && !(options.detector.other_hand && MayBeInView(X_other)) &&
          !(options.body && AnyMayBeInView(PersonShapes(away)))) {
        best = d;
        walk_W = d * dir;
      }
    }
  }
  if (!std::isfinite(best)) {
    throw std::invalid_argument(
        where +
        ": the camera sees every place within 6 m from which the person could "
        "walk in; the demonstration needs a start out of the picture");
  }
}

// --- Timing: the action in the middle of the video. ---
void SimulatedHumanDemo::Plan::PlanTiming(const MotionDraws& draws, double duration,
                                          const std::string& where) {
  const double walk_in_speed = draws.walk_in_speed, walk_out_speed = draws.walk_out_speed;
  const std::array<double, 7>& T = draws.T;
  const double start_fraction = draws.start_fraction;
  const double walk_in_s = std::max(0.8, walk_W.norm() / walk_in_speed);
  const double walk_out_s = std::max(0.8, walk_W.norm() / walk_out_speed);
  std::array<double, 9> phases = {walk_in_s, T[0], T[1], T[2], T[3], T[4], T[5], T[6], walk_out_s};
  double total = 0.0;
  for (double x : phases) total += x;
  if (total + 0.5 > duration) {
    const double scale = (duration - 0.5) / total;
    if (scale < 0.5) {
      throw std::invalid_argument(where + ": a demonstration of " + Fmt(duration) +
                                  " s is too short: this one takes " + Fmt(total) +
                                  " s (at least " + Fmt(0.5 * total + 0.5) + " s needed)");
    }
    for (double& x : phases) x *= scale;
    total *= scale;
  }
  t[0] = (duration - total) * start_fraction;
  for (int k = 0; k < 9; ++k) t[k + 1] = t[k] + phases[k];
}

// The reach through the via point and the final approach, in the times PlanTiming gave them.
void SimulatedHumanDemo::Plan::FitPath(const Vector3d& G0, const ReachPoints& points) {
  const Vector3d &pre_W = points.pre_W, &via_W = points.via_W;
  const double T_reach = t[2] - t[1], T_approach = t[3] - t[2];
  const Vector3d v_pre = -approach_W * (1.2 * 0.10 / T_approach);
  const double to_via = (via_W - rest_W).norm(), from_via = (pre_W - via_W).norm();
  reach =
      SolveViaPath(rest_W, via_W, pre_W, v_pre, T_reach * to_via / (to_via + from_via), T_reach);
  approach = QuinticHermite(pre_W, v_pre, G0, Vector3d::Zero(), T_approach);
}

// --- Frames. ---
void SimulatedHumanDemo::Plan::PlanFrames(const std::string& where) {
  frame_interaction = std::clamp(static_cast<int>(std::ceil(t[3] * fps - 1e-9)), 0, num_frames - 1);
  frame_end = std::clamp(static_cast<int>(std::floor(t[6] * fps + 1e-9)), 0, num_frames - 1);
  if (frame_end < frame_interaction) {
    throw std::invalid_argument(where + ": at " + Fmt(fps) + " fps no frame falls in the contact");
  }
  frames.resize(num_frames);
  for (int i = 0; i < num_frames; ++i) {
    FrameState& f = frames[i];
    f.body = BodyAt(i / fps);
    f.contact = i >= frame_interaction && i <= frame_end;
    f.in_view[0] = MayBeInView(f.body.X_WH);
    f.in_view[1] = options.detector.other_hand && MayBeInView(f.body.X_WH_other);
  }
}

// The detector's contact lags and FrankMocap's wrist biases (per demonstration).
void SimulatedHumanDemo::Plan::DrawDetectorBiases() {
  std::mt19937_64 det(StreamSeed(stream_seed, kStreamDetectorDemo, 0));
  std::uniform_int_distribution<int> lag(0, options.detector.contact_lag_frames);
  lag_on = lag(det);
  lag_off = lag(det);
  std::normal_distribution<double> Nw(0.0, 1.0);
  for (Vector3d& b : wrist_bias) {
    for (int i = 0; i < 3; ++i) b[i] = options.detector.wrist_noise_rad * Nw(det);
  }
}

// --- The truth. ---
HumanDemoTruth SimulatedHumanDemo::Plan::Truth(const Pose& X_WL0) const {
  const Pose X_BW = task.X_WB.inverse();
  HumanDemoTruth out;
  out.hand = hand;
  out.seed = seed;
  out.fps = fps;
  out.num_frames = num_frames;
  out.frame_interaction = frame_interaction;
  out.frame_end = frame_end;
  out.t_interaction_s = frame_interaction / fps;
  out.t_end_s = frame_end / fps;
  out.h_interaction_B = X_BW * frames[frame_interaction].body.X_WH.translation();
  out.h_end_B = X_BW * frames[frame_end].body.X_WH.translation();
  FindMidPath(X_BW, out);
  out.grasp_offset_B = X_BW.linear() * (X_WL0.linear() * grasp_H);
  out.object_start = q_start;
  out.object_end = q_end;
  out.R_BH_interaction = X_BW.linear() * frames[frame_interaction].body.X_WH.linear();
  out.knuckle_axis_B = out.R_BH_interaction.col(2);
  out.p_BG.resize(num_frames);
  out.object_q.resize(num_frames);
  out.in_contact.resize(num_frames);
  out.in_view.resize(num_frames);
  for (int i = 0; i < num_frames; ++i) {
    out.p_BG[i] = X_BW * frames[i].body.X_WH.translation();
    out.object_q[i] = frames[i].body.q;
    out.in_contact[i] = frames[i].contact;
    out.in_view[i] = frames[i].in_view[0];
  }
  out.X_BC_true = task.X_BC;
  out.X_BC_written = WrittenCalibration();
  return out;
}

// Half way along the grasp centre's path (arc length) between the two.
void SimulatedHumanDemo::Plan::FindMidPath(const Pose& X_BW, HumanDemoTruth& out) const {
  constexpr int kSamples = 2000;
  std::vector<Vector3d> path(kSamples + 1);
  std::vector<double> arc(kSamples + 1, 0.0);
  for (int k = 0; k <= kSamples; ++k) {
    const double time = out.t_interaction_s + (out.t_end_s - out.t_interaction_s) * k / kSamples;
    path[k] = X_BW * BodyAt(time).X_WH.translation();
    if (k > 0) arc[k] = arc[k - 1] + (path[k] - path[k - 1]).norm();
  }
  out.h_mid_B = path[0];
  out.t_mid_s = out.t_interaction_s;
  for (int k = 1; k <= kSamples && arc.back() > 0.0; ++k) {
    if (arc[k] < 0.5 * arc.back()) continue;
    const double a = (0.5 * arc.back() - arc[k - 1]) / (arc[k] - arc[k - 1]);
    out.h_mid_B = (1.0 - a) * path[k - 1] + a * path[k];
    out.t_mid_s =
        out.t_interaction_s + (out.t_end_s - out.t_interaction_s) * (k - 1 + a) / kSamples;
    break;
  }
}

// The X_BC written to calibration.yaml: the truth moved by the calibration error.
Pose SimulatedHumanDemo::Plan::WrittenCalibration() const {
  std::mt19937_64 cal(StreamSeed(stream_seed, kStreamCalibration, 0));
  std::normal_distribution<double> Nc(0.0, 1.0);
  Vector3d dt, dr;
  for (int i = 0; i < 3; ++i) dt[i] = options.calibration_error_m * Nc(cal);
  for (int i = 0; i < 3; ++i) dr[i] = options.calibration_error_rad * Nc(cal);
  Pose X_BC_written = task.X_BC;
  X_BC_written.translation() += dt;
  X_BC_written.linear() = RotationExp(dr) * task.X_BC.linear();
  return X_BC_written;
}

}  // namespace whirl::sim
