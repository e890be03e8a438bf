#include "whirl/sim/human_demo.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

#include "whirl/calibration/camera_to_base.h"
#include "whirl/common/file_io.h"
#include "whirl/common/pose.h"
#include "whirl/common/split_mix.h"

// The method and the source of every number: docs/simulated-kitchen-human.md.

namespace whirl::sim {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kNearM = 0.02;  // the renderer's near plane
const Vector3d kUp_W = Vector3d::UnitZ();

// Internal labels of the forearms, so that a hand's box is its hand's pixels only; the label
// images handed out carry kLabelHand / kLabelOtherHand for them.
constexpr std::uint16_t kLabelForearmInternal = 0xFF06;
constexpr std::uint16_t kLabelOtherForearmInternal = 0xFF07;

// --- Seeds: every draw is a function of (seed, stream, index). ---
// FNV-1a: a hash of a name that is the same on every platform (std::hash is not).
std::uint64_t NameHash(const std::string& name) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (unsigned char c : name) h = (h ^ c) * 0x100000001B3ULL;
  return h;
}
std::uint64_t StreamSeed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  return SplitMix(SplitMix(SplitMix(seed) ^ SplitMix(stream)) ^ index);
}
enum : std::uint64_t {
  kStreamMotion = 1,     // the person, the path, the timing (per demonstration)
  kStreamDetectorDemo,   // contact lags, FrankMocap biases (per demonstration)
  kStreamCalibration,    // the calibration error of calibration.yaml
  kStreamCamera,         // per frame: the D415's noise
  kStreamDetectorFrame,  // per frame: the detector's noise
  kStreamPerson,         // the person's build and clothes (per demonstration)
  kStreamSegmenterFrame, // per frame: the person segmentation's noise
};

// --- Minimum-jerk profiles (Flash and Hogan 1985). ---
double MinJerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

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
                       const Vector3d& v1, double T) {
  Quintic q;
  const Vector3d h = p1 - (p0 + v0 * T);
  const Vector3d hv = v1 - v0;
  q.c.row(0) = p0.transpose();
  q.c.row(1) = v0.transpose();
  q.c.row(3) = ((10.0 * h - 4.0 * hv * T) / std::pow(T, 3)).transpose();
  q.c.row(4) = ((-15.0 * h + 7.0 * hv * T) / std::pow(T, 4)).transpose();
  q.c.row(5) = ((6.0 * h - 3.0 * hv * T) / std::pow(T, 5)).transpose();
  return q;
}

// Flash and Hogan's minimum-jerk path through a via point: two quintics, from rest at p0 to
// `via` at t_via and on to p1, reached at T with velocity v1 and no acceleration, joined with
// continuous derivatives up to the fourth (the optimality condition at a via point).
struct ViaPath {
  Quintic first, second;
  double t_via = 0.0;
  Vector3d At(double t) const { return t <= t_via ? first.At(t) : second.At(t - t_via); }
};

ViaPath SolveViaPath(const Vector3d& p0, const Vector3d& via, const Vector3d& p1,
                     const Vector3d& v1, double t_via, double T) {
  // Row of the d-th derivative of [1, t, ..., t^5] at t.
  auto basis = [](double t, int d) {
    Eigen::Matrix<double, 1, 6> r = Eigen::Matrix<double, 1, 6>::Zero();
    for (int k = d; k < 6; ++k) {
      double f = 1.0;
      for (int j = 0; j < d; ++j) f *= k - j;
      r[k] = f * std::pow(t, k - d);
    }
    return r;
  };
  const double T2 = T - t_via;
  Eigen::Matrix<double, 12, 12> A = Eigen::Matrix<double, 12, 12>::Zero();
  Eigen::Matrix<double, 12, 3> b = Eigen::Matrix<double, 12, 3>::Zero();
  int row = 0;
  for (int d = 0; d < 3; ++d) A.block<1, 6>(row++, 0) = basis(0.0, d);  // p0, at rest
  b.row(0) = p0.transpose();
  A.block<1, 6>(row, 0) = basis(t_via, 0);
  b.row(row++) = via.transpose();
  A.block<1, 6>(row, 6) = basis(0.0, 0);
  b.row(row++) = via.transpose();
  for (int d = 1; d <= 4; ++d) {
    A.block<1, 6>(row, 0) = basis(t_via, d);
    A.block<1, 6>(row++, 6) = -basis(0.0, d);
  }
  A.block<1, 6>(row, 6) = basis(T2, 0);
  b.row(row++) = p1.transpose();
  A.block<1, 6>(row, 6) = basis(T2, 1);
  b.row(row++) = v1.transpose();
  A.block<1, 6>(row++, 6) = basis(T2, 2);
  const Eigen::Matrix<double, 12, 3> x = A.fullPivLu().solve(b);
  ViaPath path;
  path.first.c = x.topRows<6>();
  path.second.c = x.bottomRows<6>();
  path.t_via = t_via;
  return path;
}

Matrix3d Slerp(const Matrix3d& R0, const Matrix3d& R1, double s) {
  const Eigen::Quaterniond q0(R0), q1(R1);
  return q0.slerp(s, q1).toRotationMatrix();
}

// --- The hand: a fist on a forearm (anthropometry: docs/simulated-kitchen-human.md). ---
// In the MANO wrist frame H, origin at the grasp centre: fingers (wrist -> knuckles) along x,
// palm normal along y (towards what the palm holds), knuckle line along z.
struct HandModel {
  twin::CollisionShape fist, forearm;
  double scale = 1.0;                       // breadth / 8.5 cm
  Vector3d elbow_H = Vector3d::Zero();      // the forearm's far end, where the upper arm starts
};

HandModel MakeHandModel(double breadth_m) {
  const double s = breadth_m / 0.085;
  HandModel m;
  m.fist.kind = twin::CollisionShape::Kind::kBox;
  m.fist.size = s * Vector3d(0.10, 0.05, 0.085);
  // The bar runs across the fist 2.5 cm from its distal end and 2 cm from its finger side.
  m.fist.X_LS.translation() = s * Vector3d(-0.025, -0.005, 0.0);
  m.forearm.kind = twin::CollisionShape::Kind::kCylinder;
  m.forearm.size = Vector3d(s * 0.032, 0.25, 0.0);
  m.forearm.X_LS.linear() = Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitY()).toRotationMatrix();
  m.forearm.X_LS.translation() = Vector3d(-s * 0.075 - 0.125 + 0.01, 0.0, 0.0);
  m.scale = s;
  m.elbow_H = m.forearm.X_LS.translation() - Vector3d(0.5 * m.forearm.size.y(), 0.0, 0.0);
  return m;
}

// The corners of a shape's bounding box in its link frame.
std::array<Vector3d, 8> Corners_L(const twin::CollisionShape& s) {
  Vector3d h = s.size / 2;
  if (s.kind == twin::CollisionShape::Kind::kCylinder)
    h = Vector3d(s.size.x(), s.size.x(), s.size.y() / 2);
  if (s.kind == twin::CollisionShape::Kind::kSphere) h = Vector3d::Constant(s.size.x());
  std::array<Vector3d, 8> out;
  for (int i = 0; i < 8; ++i) {
    out[i] =
        s.X_LS * Vector3d(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
  }
  return out;
}

// Area (px^2) of the convex hull of points (Andrew's monotone chain and the shoelace formula).
double ConvexHullArea(std::vector<Vector2d> p) {
  if (p.size() < 3) return 0.0;
  std::sort(p.begin(), p.end(), [](const Vector2d& a, const Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Vector2d& o, const Vector2d& a, const Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Vector2d> hull(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  double area = 0.0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Vector2d& a = hull[i];
    const Vector2d& b = hull[(i + 1) % hull.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * std::abs(area);
}

// x rounded to `digits` decimals (the nearest double to the decimal: it prints short).
double Round(double x, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(x * scale) / scale;
}

std::string Fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", x);
  return buf;
}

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

// A cylinder of `radius` from a to b.
twin::RenderShape Limb(const Vector3d& a, const Vector3d& b, double radius, std::uint16_t label,
                 const cv::Vec3b& colour) {
  twin::RenderShape r;
  r.shape.kind = twin::CollisionShape::Kind::kCylinder;
  const Vector3d d = b - a;
  r.shape.size = Vector3d(radius, std::max(d.norm(), 1e-3), 0.0);
  r.X_WL.translation() = 0.5 * (a + b);
  r.X_WL.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(),
                                                       d.norm() > 1e-9 ? d : Vector3d::UnitZ())
                        .toRotationMatrix();
  r.label = label;
  r.colour_bgr = colour;
  return r;
}

// A detector's box [x1, y1, x2, y2] (px, pixel centres at integers) with each edge moved by
// fraction × the box's width (x) or height (y) × n[i], ordered and clipped to a W × H image.
std::array<double, 4> NoisyBox(const std::array<double, 4>& b, const std::array<double, 4>& n,
                               double fraction, int W, int H) {
  const double w = b[2] - b[0], h = b[3] - b[1];
  std::array<double, 4> o = {b[0] + fraction * w * n[0], b[1] + fraction * h * n[1],
                             b[2] + fraction * w * n[2], b[3] + fraction * h * n[3]};
  if (o[2] < o[0]) std::swap(o[0], o[2]);
  if (o[3] < o[1]) std::swap(o[1], o[3]);
  o[0] = std::clamp(o[0], -0.5, W - 0.5);
  o[2] = std::clamp(o[2], -0.5, W - 0.5);
  o[1] = std::clamp(o[1], -0.5, H - 0.5);
  o[3] = std::clamp(o[3], -0.5, H - 0.5);
  return o;
}

// Per frame, precomputed.
struct FrameState {
  BodyState body;
  bool contact = false;
  bool in_view[2] = {false, false};
};

}  // namespace

// --- Options. ---

bool SimDetectorOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& r) {
    if (why != nullptr) *why = r;
    return false;
  };
  auto probability = [](double p) { return p >= 0.0 && p <= 1.0; };
  if (!(box_noise_fraction >= 0.0 && box_noise_fraction <= 0.5)) {
    return fail("detector.box_noise_fraction must be in [0, 0.5]");
  }
  if (!probability(miss_probability)) return fail("detector.miss_probability must be in [0, 1]");
  if (!probability(min_visible_fraction))
    return fail("detector.min_visible_fraction must be in [0, 1]");
  if (!probability(state_flicker)) return fail("detector.state_flicker must be in [0, 1]");
  if (contact_lag_frames < 0 || contact_lag_frames > 1000) {
    return fail("detector.contact_lag_frames must be in 0..1000");
  }
  if (!probability(side_error)) return fail("detector.side_error must be in [0, 1]");
  if (!(wrist_noise_rad >= 0.0 && wrist_noise_rad <= M_PI)) {
    return fail("detector.wrist_noise_rad must be in [0, pi]");
  }
  return true;
}

bool SimSegmenterOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& r) {
    if (why != nullptr) *why = r;
    return false;
  };
  if (mask_resolution < 2 || mask_resolution > 1024) {
    return fail("segmenter.mask_resolution must be in 2..1024");
  }
  if (!(box_noise_fraction >= 0.0 && box_noise_fraction <= 0.5)) {
    return fail("segmenter.box_noise_fraction must be in [0, 0.5]");
  }
  if (!(miss_probability >= 0.0 && miss_probability <= 1.0)) {
    return fail("segmenter.miss_probability must be in [0, 1]");
  }
  if (min_pixels < 0) return fail("segmenter.min_pixels must be >= 0");
  return true;
}

bool SimHumanOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& r) {
    if (why != nullptr) *why = r;
    return false;
  };
  if (!(fps > 0.0 && fps <= 1000.0)) return fail("fps must be in (0, 1000]");
  if (hand && *hand != "R" && *hand != "L")
    return fail("hand must be \"R\" or \"L\", not \"" + *hand + "\"");
  if (duration_s && !(*duration_s > 0.0 && *duration_s <= 3600.0)) {
    return fail("duration_s must be in (0, 3600]");
  }
  if (!detector.IsValid(why)) return false;
  if (!segmenter.IsValid(why)) return false;
  if (!(calibration_error_m >= 0.0 && calibration_error_m <= 0.5)) {
    return fail("calibration_error_m must be in [0, 0.5]");
  }
  if (!(calibration_error_rad >= 0.0 && calibration_error_rad <= 0.5)) {
    return fail("calibration_error_rad must be in [0, 0.5]");
  }
  if (!(camera.dropout_fraction >= 0.0 && camera.dropout_fraction <= 1.0)) {
    return fail("camera.dropout_fraction must be in [0, 1]");
  }
  if (!(camera.min_depth_m >= 0.0 && camera.max_depth_m > camera.min_depth_m)) {
    return fail("camera.min_depth_m and camera.max_depth_m must satisfy 0 <= min < max");
  }
  if (!(camera.colour_noise_dn >= 0.0) || !(camera.colour_blur_px >= 0.0)) {
    return fail("camera.colour_noise_dn and camera.colour_blur_px must be >= 0");
  }
  if (camera.invalid_band_px_at_640 < 0) return fail("camera.invalid_band_px_at_640 must be >= 0");
  return true;
}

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
  HandModel hand_model;
  PersonModel person;
  double lat_sign = 1.0;          // +1: the right hand, on the person's right
  Vector3d right_W;               // the person's right (horizontal)
  Vector3d facing_W;              // where the person faces (horizontal, towards the front)
  Vector3d medial_W;              // from the demonstrating shoulder towards the other
  Vector3d shoulder_W;            // the demonstrating arm's shoulder while standing
  Vector3d shoulder_other_W;
  Vector3d rest_W, rest_other_W;  // grasp centres of the hands hanging at the sides
  Matrix3d R_rest, R_rest_other;
  Vector3d walk_W;  // where the person is at the start and end, from the standing place

  // The handle.
  Vector3d grasp_H = Vector3d::Zero();  // the grasp centre in the handle link
  Vector3d bar_axis_H = Vector3d::UnitX();
  double knuckle_sign = 1.0;
  bool bar = true;

  // The motion.
  double q_start = 0.0, q_end = 0.0;
  Vector3d approach_W;  // unit, the direction the hand comes from (out of the front)
  ViaPath reach;
  Quintic approach;
  Vector3d withdraw_W;  // the withdrawal displacement
  // Phase boundaries (s): walk in, reach, approach, dwell, move, dwell, withdraw, return, walk out.
  std::array<double, 10> t{};

  // The true contact (frames), and the detector's lags and FrankMocap's biases.
  int frame_interaction = 0, frame_end = 0;
  int lag_on = 0, lag_off = 0;
  std::array<Vector3d, 2> wrist_bias{Vector3d::Zero(), Vector3d::Zero()};

  std::vector<FrameState> frames;

  Plan(const Task& task_in, const SimHumanOptions& options_in, const Pose& X_WC_in)
      : task(task_in),
        options(options_in),
        X_WC(X_WC_in),
        X_CW(X_WC_in.inverse()),
        camera(task_in.camera, X_WC_in) {}

  Pose GraspFrame_W(double q) const {
    const Pose X_WL = HandlePose_W(task, q);
    Pose X_WH = Pose::Identity();
    X_WH.translation() = X_WL * grasp_H;
    const Vector3d z = knuckle_sign * (X_WL.linear() * bar_axis_H);
    // The forearm points towards the shoulder, but stays on the front's outer side (at least 30
    // degrees off the front's plane): a wrist bends so that the hand does not pass through a
    // door that has turned towards the person.
    const Vector3d n_out = X_WL.linear() * Vector3d::UnitY();
    Vector3d d_forearm = (shoulder_W - X_WH.translation()).normalized();
    constexpr double kMinOut = 0.5;  // sin 30 degrees
    if (d_forearm.dot(n_out) < kMinOut) {
      const Vector3d along = d_forearm - d_forearm.dot(n_out) * n_out;
      d_forearm =
          along.norm() < 1e-9
              ? n_out
              : Vector3d(kMinOut * n_out + std::sqrt(1.0 - kMinOut * kMinOut) * along.normalized());
    }
    const Vector3d x = -(d_forearm - d_forearm.dot(z) * z).normalized();
    X_WH.linear().col(0) = x;
    X_WH.linear().col(1) = z.cross(x);
    X_WH.linear().col(2) = z;
    return X_WH;
  }

  Vector3d WalkOffset(double time) const {
    if (time <= t[0] || time >= t[9]) return walk_W;
    if (time < t[1]) return walk_W * (1.0 - MinJerk((time - t[0]) / (t[1] - t[0])));
    if (time > t[8]) return walk_W * MinJerk((time - t[8]) / (t[9] - t[8]));
    return Vector3d::Zero();
  }

  double ObjectAt(double time) const {
    if (time <= t[4]) return q_start;
    if (time >= t[5]) return q_end;
    return q_start + (q_end - q_start) * MinJerk((time - t[4]) / (t[5] - t[4]));
  }

  BodyState BodyAt(double time) const {
    BodyState s;
    const Vector3d w = WalkOffset(time);
    s.offset_W = w;
    s.X_WH_other.linear() = R_rest_other;
    s.X_WH_other.translation() = rest_other_W + w;
    s.q = ObjectAt(time);
    auto phase = [&](int k) { return (time - t[k]) / (t[k + 1] - t[k]); };
    if (time < t[1] || time >= t[8]) {
      s.X_WH.linear() = R_rest;
      s.X_WH.translation() = rest_W + w;
    } else if (time < t[2]) {
      s.X_WH.linear() = Slerp(R_rest, GraspFrame_W(q_start).linear(), MinJerk(phase(1)));
      s.X_WH.translation() = reach.At(time - t[1]);
    } else if (time < t[3]) {
      s.X_WH = GraspFrame_W(q_start);
      s.X_WH.translation() = approach.At(time - t[2]);
    } else if (time <= t[6]) {
      s.X_WH = GraspFrame_W(s.q);
    } else if (time < t[7]) {
      s.X_WH = GraspFrame_W(q_end);
      s.X_WH.translation() += withdraw_W * MinJerk(phase(6));
    } else {
      const Pose X_end = GraspFrame_W(q_end);
      const double a = MinJerk(phase(7));
      s.X_WH.linear() = Slerp(X_end.linear(), R_rest, a);
      s.X_WH.translation() = (1.0 - a) * (X_end.translation() + withdraw_W) + a * rest_W;
    }
    return s;
  }

  std::vector<twin::RenderShape> HandShapes(const Pose& X_WH, bool other) const {
    const cv::Vec3b skin{125, 155, 210}, forearm{105, 135, 190};
    return {twin::RenderShape{hand_model.fist, X_WH, other ? kLabelOtherHand : kLabelHand, skin},
            twin::RenderShape{hand_model.forearm, X_WH,
                        other ? kLabelOtherForearmInternal : kLabelForearmInternal, forearm}};
  }

  // The person's body (not the hands and forearms): torso, neck, head, legs, upper arms from the
  // shoulders to the elbows (the forearms' ends), labelled kLabelPerson.
  std::vector<twin::RenderShape> PersonShapes(const BodyState& b) const {
    const PersonModel& m = person;
    const double H = m.stature_m, shoulder_z = shoulder_W.z();
    const double s = hand_model.scale;
    const Vector3d w = b.offset_W;
    Vector3d mid = 0.5 * (shoulder_W + shoulder_other_W) + w;
    mid.z() = 0.0;
    const cv::Vec3b skin{125, 155, 210}, hair{40, 45, 55};
    std::vector<twin::RenderShape> out;
    // Torso: chest depth 0.13 H, 32 cm wide (the shoulders 38 cm apart, less the upper arms),
    // from the hip joints to 3 cm above the shoulders.
    {
      twin::RenderShape t;
      t.shape.kind = twin::CollisionShape::Kind::kBox;
      const double z0 = m.hip_height_m, z1 = shoulder_z + 0.03;
      t.shape.size = Vector3d(0.13 * H, 0.32, z1 - z0);
      t.X_WL.linear().col(0) = facing_W;
      t.X_WL.linear().col(1) = kUp_W.cross(facing_W);
      t.X_WL.linear().col(2) = kUp_W;
      t.X_WL.translation() = mid + 0.5 * (z0 + z1) * kUp_W;
      t.label = kLabelPerson;
      t.colour_bgr = m.shirt_bgr;
      out.push_back(t);
    }
    const double chin_z = 0.870 * H;
    out.push_back(Limb(mid + (shoulder_z - 0.02) * kUp_W, mid + (chin_z + 0.03) * kUp_W, 0.055,
                       kLabelPerson, skin));
    {
      twin::RenderShape head;
      head.shape.kind = twin::CollisionShape::Kind::kSphere;
      head.shape.size = Vector3d(0.5 * 0.130 * H * 0.85, 0.0, 0.0);
      head.X_WL.translation() = mid + (H - 0.5 * 0.130 * H) * kUp_W;
      head.label = kLabelPerson;
      head.colour_bgr = hair;
      out.push_back(head);
    }
    // Legs: hip joints 9 cm either side of the midline, down to the floor.
    for (const double side : {-1.0, 1.0}) {
      const Vector3d hip = mid + 0.09 * side * medial_W + m.hip_height_m * kUp_W;
      out.push_back(Limb(hip, Vector3d(hip.x(), hip.y(), 0.01), 0.065, kLabelPerson,
                         m.trousers_bgr));
    }
    // Upper arms: from each shoulder to its forearm's end.
    const Vector3d& elbow_H = hand_model.elbow_H;
    out.push_back(Limb(shoulder_W + w, b.X_WH * elbow_H, 0.045 * s, kLabelPerson, m.shirt_bgr));
    if (options.detector.other_hand) {
      out.push_back(Limb(shoulder_other_W + w, b.X_WH_other * elbow_H, 0.045 * s, kLabelPerson,
                         m.shirt_bgr));
    }
    return out;
  }

  // Whether any part of a hand may be in the image: the bounding corners of its shapes, in front
  // of the camera, overlap the image's extent in normalized coordinates (conservative: a shape
  // cut by the near plane counts as in view).
  bool MayBeInView(const Pose& X_WH) const {
    return AnyMayBeInView({twin::RenderShape{hand_model.fist, X_WH}, twin::RenderShape{hand_model.forearm, X_WH}});
  }

  bool AnyMayBeInView(const std::vector<twin::RenderShape>& shapes) const {
    for (const twin::RenderShape& r : shapes) {
      const twin::CollisionShape* s = &r.shape;
      const Pose& X_WH = r.X_WL;
      int in_front = 0;
      double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
      for (const Vector3d& c_H : Corners_L(*s)) {
        const Vector3d p_C = X_CW * (X_WH * c_H);
        if (p_C.z() <= kNearM) continue;
        ++in_front;
        x0 = std::min(x0, p_C.x() / p_C.z());
        x1 = std::max(x1, p_C.x() / p_C.z());
        y0 = std::min(y0, p_C.y() / p_C.z());
        y1 = std::max(y1, p_C.y() / p_C.z());
      }
      if (in_front == 0) continue;
      if (in_front < 8) return true;
      if (x1 >= view_bounds[0] && x0 <= view_bounds[1] && y1 >= view_bounds[2] &&
          y0 <= view_bounds[3]) {
        return true;
      }
    }
    return false;
  }

  // The fist's projected area (px^2) as if nothing hid it; NaN when it reaches behind the camera.
  double FistAreaPx(const Pose& X_WH) const {
    std::vector<Vector2d> uv;
    for (const Vector3d& c_H : Corners_L(hand_model.fist)) {
      const Vector3d p_C = X_CW * (X_WH * c_H);
      const auto px = p_C.z() > kNearM ? task.camera.Project(p_C) : std::nullopt;
      if (!px) return std::numeric_limits<double>::quiet_NaN();
      uv.push_back(*px);
    }
    return ConvexHullArea(uv);
  }

  std::vector<twin::RenderShape> KitchenShapes(double q) const {
    std::vector<twin::RenderShape> out = KitchenRenderShapes(task, KitchenPositions(task, q));
    out.push_back(FloorRenderShape());
    return out;
  }

  RgbdFrame Render(int frame) const {
    const FrameState& f = frames[frame];
    std::vector<twin::RenderShape> shapes = KitchenShapes(f.body.q);
    for (const twin::RenderShape& s : HandShapes(f.body.X_WH, false)) shapes.push_back(s);
    if (options.detector.other_hand) {
      for (const twin::RenderShape& s : HandShapes(f.body.X_WH_other, true)) shapes.push_back(s);
    }
    if (options.body) {
      for (const twin::RenderShape& s : PersonShapes(f.body)) shapes.push_back(s);
    }
    RgbdOptions render = options.camera;
    render.seed = StreamSeed(stream_seed ^ SplitMix(options.camera.seed), kStreamCamera,
                             static_cast<std::uint64_t>(frame));
    return camera.Render(shapes, {}, render);
  }

  prior::DetectionFrame Detect(int frame, const Observation* seen) const;
  cv::Mat SegmentPerson(int frame, const cv::Mat& person) const;
};

// The simulated Mask R-CNN person mask from the person's true pixels (CV_8UC1, 255).
cv::Mat SimulatedHumanDemo::Plan::SegmentPerson(int frame, const cv::Mat& person) const {
  const SimSegmenterOptions& o = options.segmenter;
  std::mt19937_64 rng(
      StreamSeed(stream_seed, kStreamSegmenterFrame, static_cast<std::uint64_t>(frame)));
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  const double miss = U(rng);
  std::array<double, 4> n{};
  for (double& x : n) x = N(rng);
  cv::Mat out = cv::Mat::zeros(person.size(), CV_8UC1);
  if (cv::countNonZero(person) < o.min_pixels || miss < o.miss_probability) return out;
  // The box in the detector's convention (pixel edges at ±0.5), then as whole pixels.
  const cv::Rect truth = cv::boundingRect(person);
  const std::array<double, 4> b = NoisyBox(
      {truth.x - 0.5, truth.y - 0.5, truth.x + truth.width - 0.5, truth.y + truth.height - 0.5}, n,
      o.box_noise_fraction, person.cols, person.rows);
  const int u0 = std::clamp(static_cast<int>(std::lround(b[0] + 0.5)), 0, person.cols - 1);
  const int v0 = std::clamp(static_cast<int>(std::lround(b[1] + 0.5)), 0, person.rows - 1);
  const int u1 = std::clamp(static_cast<int>(std::lround(b[2] + 0.5)), u0 + 1, person.cols);
  const int v1 = std::clamp(static_cast<int>(std::lround(b[3] + 0.5)), v0 + 1, person.rows);
  const cv::Rect box(u0, v0, u1 - u0, v1 - v0);
  // The RoI's soft mask at the head's resolution, back at the box's size, thresholded at 0.5.
  cv::Mat roi, coarse, back;
  person(box).convertTo(roi, CV_32F, 1.0 / 255.0);
  cv::resize(roi, coarse, cv::Size(o.mask_resolution, o.mask_resolution), 0, 0, cv::INTER_AREA);
  cv::resize(coarse, back, box.size(), 0, 0, cv::INTER_LINEAR);
  cv::Mat keep = back > 0.5;
  keep.copyTo(out(box));
  return out;
}

// One frame's detections (a detections.jsonl line). `seen` is null for a frame not rendered (no
// hand in view): every random draw is made either way, so the detections do not depend on
// whether the frame was rendered.
prior::DetectionFrame SimulatedHumanDemo::Plan::Detect(int frame, const Observation* seen) const {
  const SimDetectorOptions& d = options.detector;
  const FrameState& f = frames[frame];
  std::mt19937_64 rng(
      StreamSeed(stream_seed, kStreamDetectorFrame, static_cast<std::uint64_t>(frame)));
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  const int W = task.camera.width_px, H = task.camera.height_px;
  auto noisy_box = [&](const std::array<double, 4>& b, const std::array<double, 4>& n) {
    std::array<double, 4> o = NoisyBox(b, n, d.box_noise_fraction, W, H);
    for (double& x : o) x = Round(x, 2);
    return o;
  };

  prior::DetectionFrame out;
  out.frame = frame;
  out.t_s = frame / fps;
  out.line = frame + 1;  // its line in the demonstration's detections.jsonl
  const bool object_seen = seen != nullptr && seen->object.count > 0;
  const std::array<double, 4> object_box =
      object_seen ? seen->object.Box() : std::array<double, 4>{};
  for (int k = 0; k < 2; ++k) {
    // Always the same draws, in the same order.
    const double u_miss = U(rng);
    std::array<double, 4> n_box;
    for (double& x : n_box) x = N(rng);
    const double u_score = U(rng), u_flicker = U(rng), u_choice = U(rng), u_side = U(rng);
    Vector3d n_wrist;
    for (int i = 0; i < 3; ++i) n_wrist[i] = N(rng);
    if (k == 1 && !d.other_hand) continue;
    if (seen == nullptr || seen->hand[k].count == 0) continue;
    const Pose& X_WH = k == 0 ? f.body.X_WH : f.body.X_WH_other;
    const double area = FistAreaPx(X_WH);
    const double visible =
        std::isfinite(area) && area > 0.0 ? std::min(1.0, seen->hand[k].count / area) : 1.0;
    if (visible < d.min_visible_fraction || u_miss < d.miss_probability) continue;
    const std::array<double, 4> box = noisy_box(seen->hand[k].Box(), n_box);
    int state = 0;
    if (k == 0) {
      const bool contact = frame >= frame_interaction + lag_on && frame <= frame_end + lag_off;
      const bool wrong = u_flicker < d.state_flicker;
      if (contact) {
        state = wrong ? (u_choice < 0.5 ? 0 : 1) : 4;
      } else {
        const double to_handle_m =
            (X_WH.translation() - HandlePose_W(task, f.body.q).translation()).norm();
        state = wrong && to_handle_m <= 0.20 ? (u_choice < 0.5 ? 3 : 4) : 0;
      }
    } else {
      state = u_flicker < d.state_flicker ? 1 : 0;
    }
    const bool right = (k == 0) == (hand == "R");
    const bool side_right = u_side < d.side_error ? !right : right;
    const double score = std::clamp(0.999 - 0.25 * (1.0 - visible) - 0.04 * u_score, 0.5, 0.999);
    std::array<double, 3> offset{0.0, 0.0, 0.0};
    if ((state == 3 || state == 4) && object_seen) {
      const Vector2d v(0.5 * (object_box[0] + object_box[2] - box[0] - box[2]),
                       0.5 * (object_box[1] + object_box[3] - box[1] - box[3]));
      if (v.norm() > 1e-9) {
        offset = {Round(v.norm() / 1e4, 7), Round(v.x() / v.norm(), 4), Round(v.y() / v.norm(), 4)};
      }
    }
    prior::HandDetection h;
    h.bbox_px = box;
    h.score = Round(score, 4);
    h.state = static_cast<prior::ContactState>(state);
    h.side = side_right ? prior::HandSide::kRight : prior::HandSide::kLeft;
    h.offset = offset;
    if (d.wrist_rotation) {
      const Matrix3d R_CH = X_CW.linear() * X_WH.linear();
      const Matrix3d R_err = RotationExp(wrist_bias[k] + d.wrist_noise_rad * n_wrist);
      const Vector3d aa = RotationLog(R_err * R_CH);
      h.wrist_axis_angle_C = Vector3d(Round(aa.x(), 5), Round(aa.y(), 5), Round(aa.z(), 5));
    }
    out.hands.push_back(h);
  }
  {
    std::array<double, 4> n_box;
    for (double& x : n_box) x = N(rng);
    const double u_score = U(rng);
    // The object the hand holds, when the hand is in the picture (100DOH's object box).
    if (f.contact && object_seen && seen->hand[0].count > 0) {
      out.objects.push_back({noisy_box(object_box, n_box), Round(0.6 + 0.35 * u_score, 4)});
    }
  }
  return out;
}

// --- The demonstration. ---

namespace {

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

}  // namespace

SimulatedHumanDemo::SimulatedHumanDemo(const Task& task, const SimHumanOptions& options) {
  const std::string where = task.file.string();
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(where + ": simulated human: " + why);
  auto plan = std::make_unique<Plan>(task, options, task.X_WB * task.X_BC);
  Plan& p = *plan;
  p.hand = options.hand.value_or(task.demo.hand);
  if (p.hand != "R" && p.hand != "L") {
    throw std::invalid_argument(where + ": field 'demo.hand': \"" + p.hand + "\" is not R or L");
  }
  p.seed = options.seed.value_or(task.demo.seed);
  p.stream_seed = SplitMix(p.seed) ^ NameHash(task.name);
  p.fps = options.fps;
  const double duration = options.duration_s.value_or(task.demo.duration_s);
  p.num_frames = std::max(1, static_cast<int>(std::lround(duration * p.fps)));
  p.view_bounds = ViewBounds(task.camera);

  const twin::RobotModel& kitchen = task.kitchen;
  const twin::Joint& joint = kitchen.joints()[kitchen.JointIndex(task.object_joint)];

  // --- Every draw of the motion, in a fixed order. ---
  std::mt19937_64 rng(StreamSeed(p.stream_seed, kStreamMotion, 0));
  auto U = [&rng](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto N = [&rng](double sigma, double clip) {
    return std::clamp(sigma * std::normal_distribution<double>(0.0, 1.0)(rng), -clip, clip);
  };
  const double deg = M_PI / 180.0;
  const double breadth_m = U(0.075, 0.090);
  const double u_offset = U(-1.0, 1.0);
  const double displacement_drawn = task.type == TaskType::kDrawer ? U(0.18, 0.28)
                                    : task.type == TaskType::kDoor ? U(0.8, 1.3)
                                                                   : U(0.9, 1.3);
  const double standoff_m = U(0.30, 0.40), shoulder_height_m = U(1.30, 1.45);
  const double u_lateral = U(0.0, 1.0);
  const double approach_yaw = N(8.0 * deg, 20.0 * deg), approach_pitch = N(8.0 * deg, 20.0 * deg);
  const double via_fraction = U(0.4, 0.6), via_up_m = U(0.04, 0.10), via_out_m = U(0.03, 0.08);
  const double withdraw_m = U(0.12, 0.18);
  const double walk_in_speed = U(0.7, 1.0), walk_out_speed = U(0.7, 1.0);
  std::array<double, 7> T = {U(0.9, 1.4),
                             U(0.5, 0.8),
                             U(0.3, 0.6),
                             task.type == TaskType::kDrawer ? U(1.0, 1.8)
                             : task.type == TaskType::kDoor ? U(1.2, 2.0)
                                                            : U(1.4, 2.2),
                             U(0.3, 0.6),
                             U(0.5, 0.8),
                             U(0.8, 1.3)};
  const double start_fraction = U(0.3, 0.7);

  // --- The handle: the shape at the grasp point, a bar (one long axis) or a knob. ---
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
    p.bar = h[longest] > 2.0 * rest.maxCoeff();
    p.bar_axis_H = p.bar ? Vector3d(grip->X_LS.linear().col(longest)) : Vector3d::UnitX();
    free_half_m = p.bar ? h[longest] : 0.0;
    for (const twin::CollisionShape& s : handle_link.collisions) {
      if (&s == grip) continue;
      const double c = s.X_LS.translation().dot(p.bar_axis_H);
      const Vector3d hs = HalfExtents(s);
      double extent = 0.0;
      for (int i = 0; i < 3; ++i)
        extent += std::abs(s.X_LS.linear().col(i).dot(p.bar_axis_H)) * hs[i];
      if (std::abs(c) > extent) free_half_m = std::min(free_half_m, std::abs(c) - extent);
    }
  }
  p.hand_model = MakeHandModel(breadth_m);
  const double max_offset_m =
      p.bar ? std::clamp(free_half_m - 0.5 * breadth_m - 0.005, 0.0, 0.05) : 0.0;
  p.grasp_H = max_offset_m * u_offset * p.bar_axis_H;

  // --- How far the object moves: as people do, beyond the success criterion, within limits. ---
  p.q_start = task.object_start;
  const double d_min = task.success.joint_displacement_min;
  const double displacement = std::max(displacement_drawn, 1.15 * d_min);
  p.q_end =
      task.goal == TaskGoal::kOpen
          ? std::min(p.q_start + displacement, joint.upper - 0.01 * (joint.upper - joint.lower))
          : std::max(p.q_start - displacement, joint.lower);
  if (std::abs(p.q_end - p.q_start) < d_min) {
    throw std::invalid_argument(where + ": object joint '" + joint.name + "' cannot move " +
                                Fmt(d_min) + " from " + Fmt(p.q_start) +
                                " towards the goal within its limits [" + Fmt(joint.lower) + ", " +
                                Fmt(joint.upper) + "]");
  }

  // --- The person: standing in front of the handle, out of the way of what moves. ---
  const Pose X_WL0 = HandlePose_W(task, p.q_start);
  const Vector3d G0 = X_WL0 * p.grasp_H;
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
  p.right_W = (-n_h).cross(kUp_W);
  p.lat_sign = p.hand == "R" ? 1.0 : -1.0;
  double come_out_m = 0.0;
  for (int k = 0; k <= 40; ++k) {
    const double q = p.q_start + (p.q_end - p.q_start) * k / 40.0;
    come_out_m = std::max(come_out_m, (HandlePose_W(task, q) * p.grasp_H - G0).dot(n_h));
  }
  Vector3d lateral = p.right_W * (0.16 * u_lateral - 0.08);
  if (task.type == TaskType::kDoor) {
    // Beside the door's swing, on its free edge's side.
    const std::vector<Pose> X_WL = kitchen.ForwardKinematics(KitchenPositions(task, p.q_start));
    const Vector3d axis_point = X_WL[joint.parent_link] * joint.X_PJ.translation();
    Vector3d free = G0 - axis_point;
    free -= free.dot(n_h) * n_h + free.dot(kUp_W) * kUp_W;
    if (free.norm() > 1e-6) lateral = free.normalized() * (0.20 + 0.10 * u_lateral);
  }
  p.shoulder_W = G0 + n_h * (come_out_m + standoff_m) + lateral;
  p.shoulder_W.z() = shoulder_height_m;
  const Vector3d medial = -p.lat_sign * p.right_W;
  p.rest_W = p.shoulder_W - 0.05 * medial - 0.64 * kUp_W;
  p.R_rest.col(0) = -kUp_W;
  p.R_rest.col(1) = medial;
  p.R_rest.col(2) = (-kUp_W).cross(medial);
  const Vector3d shoulder_other = p.shoulder_W + 0.38 * medial;
  p.shoulder_other_W = shoulder_other;
  p.medial_W = medial;
  p.facing_W = -n_h;
  {
    // The build from the shoulder height; clothes from a few common colours (an assumption).
    std::mt19937_64 build(StreamSeed(p.stream_seed, kStreamPerson, 0));
    p.person.stature_m = shoulder_height_m / 0.818;
    p.person.hip_height_m = 0.530 * p.person.stature_m;
    static const cv::Vec3b kShirts[] = {{150, 90, 40},  {60, 60, 160},  {70, 120, 60},
                                        {200, 200, 200}, {50, 50, 50},  {40, 130, 190},
                                        {120, 80, 110},  {170, 150, 120}};
    static const cv::Vec3b kTrousers[] = {{90, 60, 40}, {40, 40, 40}, {110, 120, 130},
                                          {70, 100, 120}, {60, 80, 60}};
    p.person.shirt_bgr = kShirts[std::uniform_int_distribution<int>(0, 7)(build)];
    p.person.trousers_bgr = kTrousers[std::uniform_int_distribution<int>(0, 4)(build)];
  }
  p.rest_other_W = shoulder_other + 0.05 * medial - 0.64 * kUp_W;
  p.R_rest_other.col(0) = -kUp_W;
  p.R_rest_other.col(1) = -medial;
  p.R_rest_other.col(2) = (-kUp_W).cross(-medial);

  // The knuckle line along the bar, the palm on it: down on a horizontal bar (an overhand
  // grip), towards the body's midline on a vertical one (thumb up).
  {
    const Matrix3d R = p.GraspFrame_W(p.q_start).linear();
    const bool vertical = std::abs(R.col(2).dot(kUp_W)) > 0.7;
    const bool flip = vertical ? R.col(1).dot(medial) < 0.0 : R.col(1).dot(kUp_W) > 0.0;
    p.knuckle_sign = flip ? -1.0 : 1.0;
  }

  // --- The path: reach through a via point, the final approach, the withdrawal. ---
  p.approach_W = (Eigen::AngleAxisd(approach_yaw, kUp_W) *
                  Eigen::AngleAxisd(approach_pitch, p.right_W) * n_out0)
                     .normalized();
  const Vector3d pre_W = G0 + 0.10 * p.approach_W;
  const Vector3d via_W =
      p.rest_W + via_fraction * (pre_W - p.rest_W) + via_up_m * kUp_W + via_out_m * n_h;
  {
    const Vector3d G_end = p.GraspFrame_W(p.q_end).translation();
    const Vector3d n_end = HandlePose_W(task, p.q_end).linear() * Vector3d::UnitY();
    p.withdraw_W = withdraw_m * (n_end + (p.shoulder_W - G_end).normalized()).normalized();
  }

  // --- Where the person comes from: the nearest place out of the picture. ---
  {
    const Vector3d candidates[] = {p.right_W, -p.right_W, n_h, (p.right_W + n_h).normalized(),
                                   (n_h - p.right_W).normalized()};
    double best = std::numeric_limits<double>::infinity();
    for (const Vector3d& dir : candidates) {
      for (double d = 0.5; d <= 6.0 && d < best; d += 0.25) {
        Pose X_act(p.R_rest), X_other(p.R_rest_other);
        X_act.translation() = p.rest_W + d * dir;
        X_other.translation() = p.rest_other_W + d * dir;
        BodyState away;
        away.X_WH = X_act;
        away.X_WH_other = X_other;
        away.offset_W = d * dir;
        if (!p.MayBeInView(X_act) && !(options.detector.other_hand && p.MayBeInView(X_other)) &&
            !(options.body && p.AnyMayBeInView(p.PersonShapes(away)))) {
          best = d;
          p.walk_W = d * dir;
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
  {
    const double walk_in_s = std::max(0.8, p.walk_W.norm() / walk_in_speed);
    const double walk_out_s = std::max(0.8, p.walk_W.norm() / walk_out_speed);
    std::array<double, 9> phases = {walk_in_s, T[0], T[1], T[2],      T[3],
                                    T[4],      T[5], T[6], walk_out_s};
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
    p.t[0] = (duration - total) * start_fraction;
    for (int k = 0; k < 9; ++k) p.t[k + 1] = p.t[k] + phases[k];
  }
  {
    const double T_reach = p.t[2] - p.t[1], T_approach = p.t[3] - p.t[2];
    const Vector3d v_pre = -p.approach_W * (1.2 * 0.10 / T_approach);
    const double to_via = (via_W - p.rest_W).norm(), from_via = (pre_W - via_W).norm();
    p.reach = SolveViaPath(p.rest_W, via_W, pre_W, v_pre, T_reach * to_via / (to_via + from_via),
                           T_reach);
    p.approach = QuinticHermite(pre_W, v_pre, G0, Vector3d::Zero(), T_approach);
  }

  // --- Frames. ---
  p.frame_interaction =
      std::clamp(static_cast<int>(std::ceil(p.t[3] * p.fps - 1e-9)), 0, p.num_frames - 1);
  p.frame_end =
      std::clamp(static_cast<int>(std::floor(p.t[6] * p.fps + 1e-9)), 0, p.num_frames - 1);
  if (p.frame_end < p.frame_interaction) {
    throw std::invalid_argument(where + ": at " + Fmt(p.fps) +
                                " fps no frame falls in the contact");
  }
  p.frames.resize(p.num_frames);
  for (int i = 0; i < p.num_frames; ++i) {
    FrameState& f = p.frames[i];
    f.body = p.BodyAt(i / p.fps);
    f.contact = i >= p.frame_interaction && i <= p.frame_end;
    f.in_view[0] = p.MayBeInView(f.body.X_WH);
    f.in_view[1] = options.detector.other_hand && p.MayBeInView(f.body.X_WH_other);
  }
  {
    std::mt19937_64 det(StreamSeed(p.stream_seed, kStreamDetectorDemo, 0));
    std::uniform_int_distribution<int> lag(0, options.detector.contact_lag_frames);
    p.lag_on = lag(det);
    p.lag_off = lag(det);
    std::normal_distribution<double> Nw(0.0, 1.0);
    for (Vector3d& b : p.wrist_bias) {
      for (int i = 0; i < 3; ++i) b[i] = options.detector.wrist_noise_rad * Nw(det);
    }
  }

  // --- The truth. ---
  const Pose X_BW = task.X_WB.inverse();
  HumanDemoTruth& t = truth_;
  t.hand = p.hand;
  t.seed = p.seed;
  t.fps = p.fps;
  t.num_frames = p.num_frames;
  t.frame_interaction = p.frame_interaction;
  t.frame_end = p.frame_end;
  t.t_interaction_s = p.frame_interaction / p.fps;
  t.t_end_s = p.frame_end / p.fps;
  t.h_interaction_B = X_BW * p.frames[p.frame_interaction].body.X_WH.translation();
  t.h_end_B = X_BW * p.frames[p.frame_end].body.X_WH.translation();
  {
    // Half way along the grasp centre's path (arc length) between the two.
    constexpr int kSamples = 2000;
    std::vector<Vector3d> path(kSamples + 1);
    std::vector<double> arc(kSamples + 1, 0.0);
    for (int k = 0; k <= kSamples; ++k) {
      const double time = t.t_interaction_s + (t.t_end_s - t.t_interaction_s) * k / kSamples;
      path[k] = X_BW * p.BodyAt(time).X_WH.translation();
      if (k > 0) arc[k] = arc[k - 1] + (path[k] - path[k - 1]).norm();
    }
    t.h_mid_B = path[0];
    t.t_mid_s = t.t_interaction_s;
    for (int k = 1; k <= kSamples && arc.back() > 0.0; ++k) {
      if (arc[k] < 0.5 * arc.back()) continue;
      const double a = (0.5 * arc.back() - arc[k - 1]) / (arc[k] - arc[k - 1]);
      t.h_mid_B = (1.0 - a) * path[k - 1] + a * path[k];
      t.t_mid_s = t.t_interaction_s + (t.t_end_s - t.t_interaction_s) * (k - 1 + a) / kSamples;
      break;
    }
  }
  t.grasp_offset_B = X_BW.linear() * (X_WL0.linear() * p.grasp_H);
  t.object_start = p.q_start;
  t.object_end = p.q_end;
  t.R_BH_interaction = X_BW.linear() * p.frames[p.frame_interaction].body.X_WH.linear();
  t.knuckle_axis_B = t.R_BH_interaction.col(2);
  t.p_BG.resize(p.num_frames);
  t.object_q.resize(p.num_frames);
  t.in_contact.resize(p.num_frames);
  t.in_view.resize(p.num_frames);
  for (int i = 0; i < p.num_frames; ++i) {
    t.p_BG[i] = X_BW * p.frames[i].body.X_WH.translation();
    t.object_q[i] = p.frames[i].body.q;
    t.in_contact[i] = p.frames[i].contact;
    t.in_view[i] = p.frames[i].in_view[0];
  }
  t.X_BC_true = task.X_BC;
  {
    std::mt19937_64 cal(StreamSeed(p.stream_seed, kStreamCalibration, 0));
    std::normal_distribution<double> Nc(0.0, 1.0);
    Vector3d dt, dr;
    for (int i = 0; i < 3; ++i) dt[i] = options.calibration_error_m * Nc(cal);
    for (int i = 0; i < 3; ++i) dr[i] = options.calibration_error_rad * Nc(cal);
    t.X_BC_written = task.X_BC;
    t.X_BC_written.translation() += dt;
    t.X_BC_written.linear() = RotationExp(dr) * task.X_BC.linear();
  }
  plan_ = std::move(plan);
}

SimulatedHumanDemo::~SimulatedHumanDemo() = default;
SimulatedHumanDemo::SimulatedHumanDemo(SimulatedHumanDemo&&) noexcept = default;
SimulatedHumanDemo& SimulatedHumanDemo::operator=(SimulatedHumanDemo&&) noexcept = default;

const calibration::CameraModel& SimulatedHumanDemo::camera() const { return plan_->task.camera; }

HumanDemoFrame SimulatedHumanDemo::Frame(int frame, bool render_out_of_view) const {
  const Plan& p = *plan_;
  if (frame < 0 || frame >= p.num_frames) {
    throw std::invalid_argument(p.task.file.string() + ": simulated human: frame " +
                                std::to_string(frame) + " is outside 0.." +
                                std::to_string(p.num_frames - 1));
  }
  HumanDemoFrame out;
  out.frame = frame;
  out.t_s = frame / p.fps;
  const FrameState& f = p.frames[frame];
  if (!render_out_of_view && !f.in_view[0] && !f.in_view[1]) {
    out.detections = p.Detect(frame, nullptr);
    return out;
  }
  out.rgbd = p.Render(frame);
  Observation seen;
  for (int v = 0; v < out.rgbd.label.rows; ++v) {
    auto* row = out.rgbd.label.ptr<std::uint16_t>(v);
    for (int u = 0; u < out.rgbd.label.cols; ++u) {
      switch (row[u]) {
        case kLabelHand:
          seen.hand[0].Add(u, v);
          break;
        case kLabelOtherHand:
          seen.hand[1].Add(u, v);
          break;
        case kLabelObject:
          seen.object.Add(u, v);
          break;
        case kLabelForearmInternal:
          row[u] = kLabelHand;
          break;
        case kLabelOtherForearmInternal:
          row[u] = kLabelOtherHand;
          break;
        default:
          break;
      }
    }
  }
  out.detections = p.Detect(frame, &seen);
  if (p.options.segmenter.enabled) {
    // The person's true pixels: the body and both hands on their forearms.
    const cv::Mat& l = out.rgbd.label;
    out.person_mask =
        p.SegmentPerson(frame, (l == kLabelHand) | (l == kLabelOtherHand) | (l == kLabelPerson));
  }
  return out;
}

// --- Files. ---

namespace {

void WriteFile(const std::filesystem::path& path, const std::string& text) {
  WriteTextFileAtomically(path, text);
}

void WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path.string() + ": cannot write: " + e.what());
  }
  if (!ok) throw std::runtime_error(path.string() + ": cannot write");
}

void EmitVector(YAML::Emitter& out, const char* key, const Vector3d& v) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z()
      << YAML::EndSeq;
}

void EmitPose(YAML::Emitter& out, const char* key, const Pose& X) {
  const Eigen::Vector4d q = QuaternionXyzw(X);
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  EmitVector(out, "translation", X.translation());
  out << YAML::Key << "quaternion_xyzw" << YAML::Value << YAML::Flow << YAML::BeginSeq << q[0]
      << q[1] << q[2] << q[3] << YAML::EndSeq;
  out << YAML::EndMap;
}

std::string TruthYaml(const Task& task, const HumanDemoTruth& t) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::Comment("whirl sim human: the truth of a simulated demonstration of " +
                       task.file.filename().string() +
                       " (docs/simulated-kitchen-human.md); B frame, m, rad, s");
  out << YAML::BeginMap;
  out << YAML::Key << "task" << YAML::Value << task.name;
  out << YAML::Key << "hand" << YAML::Value << t.hand;
  out << YAML::Key << "seed" << YAML::Value << t.seed;
  out << YAML::Key << "fps" << YAML::Value << t.fps;
  out << YAML::Key << "num_frames" << YAML::Value << t.num_frames;
  out << YAML::Key << "frame_interaction" << YAML::Value << t.frame_interaction;
  out << YAML::Key << "frame_end" << YAML::Value << t.frame_end;
  out << YAML::Key << "t_interaction" << YAML::Value << t.t_interaction_s;
  out << YAML::Key << "t_mid" << YAML::Value << t.t_mid_s;
  out << YAML::Key << "t_end" << YAML::Value << t.t_end_s;
  EmitVector(out, "h_interaction", t.h_interaction_B);
  EmitVector(out, "h_mid", t.h_mid_B);
  EmitVector(out, "h_end", t.h_end_B);
  EmitVector(out, "grasp_offset", t.grasp_offset_B);
  out << YAML::Key << "object_start" << YAML::Value << t.object_start;
  out << YAML::Key << "object_end" << YAML::Value << t.object_end;
  EmitVector(out, "knuckle_axis", t.knuckle_axis_B);
  Pose X_BH = Pose::Identity();
  X_BH.linear() = t.R_BH_interaction;
  X_BH.translation() = t.h_interaction_B;
  EmitPose(out, "X_BH_interaction", X_BH);
  EmitPose(out, "X_BC_true", t.X_BC_true);
  EmitPose(out, "X_BC_written", t.X_BC_written);
  out << YAML::EndMap;
  if (!out.good()) throw std::runtime_error("ground_truth.yaml: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

std::string TrackCsv(const HumanDemoTruth& t) {
  std::string csv = "frame,t_s,p_BG_x_m,p_BG_y_m,p_BG_z_m,object_q,in_contact,in_view\n";
  char line[160];
  for (int i = 0; i < t.num_frames; ++i) {
    std::snprintf(line, sizeof(line), "%d,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%d\n", i, i / t.fps,
                  t.p_BG[i].x(), t.p_BG[i].y(), t.p_BG[i].z(), t.object_q[i],
                  t.in_contact[i] ? 1 : 0, t.in_view[i] ? 1 : 0);
    csv += line;
  }
  return csv;
}

}  // namespace

HumanDemoTruth WriteSimHumanDemo(const Task& task, const SimHumanOptions& options,
                                 const std::filesystem::path& dir,
                                 const std::function<void(int, int)>& progress) {
  const SimulatedHumanDemo demo(task, options);
  std::vector<std::string> subs = {"frames", "depth", "labels"};
  if (options.segmenter.enabled) subs.push_back("masks");
  for (const std::string& sub : subs) {
    std::error_code ec;
    std::filesystem::create_directories(dir / sub, ec);
    if (ec)
      throw std::runtime_error((dir / sub).string() + ": cannot create the folder (" +
                               ec.message() + ")");
  }
  prior::Detections detections;
  const int n = demo.num_frames();
  for (int i = 0; i < n; ++i) {
    const HumanDemoFrame f = demo.Frame(i, /*render_out_of_view=*/true);
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    WritePng(dir / "frames" / name, f.rgbd.colour_bgr);
    WritePng(dir / "depth" / name, f.rgbd.depth_mm);
    WritePng(dir / "labels" / name, f.rgbd.label);
    if (!f.person_mask.empty()) WritePng(dir / "masks" / name, f.person_mask);
    detections.frames.push_back(f.detections);
    if (progress) progress(i + 1, n);
  }
  const HumanDemoTruth& truth = demo.truth();
  prior::SaveDetectionsJsonl(detections, dir / "detections.jsonl");
  calibration::SaveCameraYaml(task.camera, dir / "camera.yaml");
  calibration::CalibrationResult calibration;
  calibration.X_BC = truth.X_BC_written;
  calibration.X_MT = Pose::Identity();
  calibration.camera = task.camera;
  calibration.stddev_translation_m = Vector3d::Constant(options.calibration_error_m);
  calibration.stddev_rotation_rad = Vector3d::Constant(options.calibration_error_rad);
  calibration::SaveCalibrationYaml(calibration, dir / "calibration.yaml");
  WriteFile(dir / "ground_truth.yaml", TruthYaml(task, truth));
  WriteFile(dir / "ground_truth_track.csv", TrackCsv(truth));
  return truth;
}

}  // namespace whirl::sim
