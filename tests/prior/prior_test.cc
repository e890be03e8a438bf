#include "whirl/prior/prior.h"
#include "whirl/prior/prior_file.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "fixtures.h"
#include "test_tmp.h"
#include "whirl/calibration/camera_to_base.h"
#include "whirl/calibration/depth_lifting.h"

namespace whirl::prior {
namespace {

namespace fs = std::filesystem;
using calibration::CameraModel;
using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

// ---------------------------------------------------------------------------------------------
// A synthetic demonstration: a D415-like colour camera (with distortion) at a known X_BC looks at
// a cabinet front (the plane y = -0.9 of B) and the floor. The hand is an 8 cm square plate facing
// the camera, PriorOptions' default hand_depth_offset_m in front of the grasp centre along the
// camera ray (what that offset models, so that these tests check the pipeline, not the offset's
// value: the simulated demonstrations of tests/sim/human_demo_prior_test.cc check that), and the grasp centre follows a known path: a reach
// along -y (slightly downwards) to a drawer handle, 30 frames of contact while pulling the drawer
// 20 cm out along +y, and a release. Each segment is a minimum-jerk profile, as human reaches are.
// ---------------------------------------------------------------------------------------------

constexpr int kFrames = 90;
constexpr int kContactBegin = 36;  // first frame in contact (truth)
constexpr int kContactEnd = 65;    // last frame in contact (truth)
constexpr double kFps = 30.0;
const Vector3d kStart(0.10, -0.40, 0.85);
const Vector3d kHandle(0.10, -0.86, 0.80);
const Vector3d kOpen(0.10, -0.66, 0.80);
const Vector3d kAway(0.30, -0.50, 1.00);
constexpr double kPlateHalfM = 0.04;
const double kPlateAheadM = PriorOptions{}.hand_depth_offset_m;
constexpr double kCabinetY = -0.9;
constexpr double kDeg = M_PI / 180.0;

double MinJerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

Vector3d TruthAt(int k) {
  if (k <= kContactBegin) return kStart + MinJerk(double(k) / kContactBegin) * (kHandle - kStart);
  if (k <= kContactEnd) {
    return kHandle +
           MinJerk(double(k - kContactBegin) / (kContactEnd - kContactBegin)) * (kOpen - kHandle);
  }
  return kOpen + MinJerk(double(k - kContactEnd) / (kFrames - 1 - kContactEnd)) * (kAway - kOpen);
}

// The reach is a straight line, so its direction is the true approach: yaw 0, pitch below 0.
const double kTrueYaw = 0.0;
const double kTruePitch = std::asin((kHandle - kStart).normalized().z());

CameraModel D415Colour() { return whirl::testing::D415LikeCamera(); }

// X_BC of a camera at p_BC looking at target_B, image x horizontal.
Pose LookAt(const Vector3d& p_BC, const Vector3d& target_B) {
  const Vector3d z = (target_B - p_BC).normalized();
  const Vector3d x = z.cross(Vector3d::UnitZ()).normalized();
  const Vector3d y = z.cross(x);
  Pose X = Pose::Identity();
  X.linear() << x, y, z;
  X.translation() = p_BC;
  return X;
}

// The gripper axes of docs/notation.md, "The action Ψ", derived independently of prior.cc:
// pointing at (yaw, pitch), the closing direction at roll 0 (horizontal) and the handle axis it
// grasps (up).
struct Axes {
  Vector3d pointing, closing, up;
};
Axes GripperAxes(double yaw, double pitch) {
  const Matrix3d R =
      (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, -Vector3d::UnitX()))
          .toRotationMatrix();
  return {R * -Vector3d::UnitY(), R * Vector3d::UnitX(), R * Vector3d::UnitZ()};
}

struct DemoOptions {
  std::uint64_t seed = 7;
  HandSide task_hand = HandSide::kRight;
  bool hands = true;                 // false: the detector never finds a hand
  bool contact = true;               // false: the task hand never touches anything
  double missed = 0.08;              // the task hand is not detected in a frame
  double flicker = 0.12;             // in contact: the detector says "no contact"
  double false_contact = 0.05;       // not in contact: the detector says "portable object"
  double other_contact = 0.1;        // the other hand (resting, self-contact): "portable object"
  double box_noise_px = 2.0;         // 1σ of each box coordinate
  bool depth_valid = true;           // false: every depth pixel is 0 (no depth)
  bool wrist = false;                // write FrankMocap wrist orientations
  double roll_rad = 0.0;             // the roll they imply
  std::set<int> skipped = {20, 21};  // frames the detector did not process (no line)
};

struct Demo {
  CameraModel camera;
  Pose X_BC;
  Detections detections;
  std::vector<cv::Mat> depth;  // by frame index
  DepthForFrame DepthSource() const {
    return [this](int frame) { return depth.at(frame); };
  }
};

Demo MakeDemo(const DemoOptions& o) {
  Demo demo;
  demo.camera = D415Colour();
  demo.X_BC = LookAt({0.8, 0.25, 1.35}, {0.1, -0.75, 0.8});
  const Pose X_CB = demo.X_BC.inverse();
  const int W = demo.camera.width_px, H = demo.camera.height_px;
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);

  // The static scene without noise: depth along z of C of the cabinet front and the floor.
  const calibration::DepthLifter lifter(demo.camera);
  const Vector3d o_B = demo.X_BC.translation();
  std::vector<Vector2d> ray(W * H);
  std::vector<double> background(W * H, 0.0);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      ray[v * W + u] = lifter.Ray(u, v).cast<double>();
      const Vector3d d_B =
          demo.X_BC.linear() * Vector3d(ray[v * W + u].x(), ray[v * W + u].y(), 1.0);
      double z = INFINITY;
      if (d_B.y() < 0) {
        const double s = (kCabinetY - o_B.y()) / d_B.y();
        const Vector3d p = o_B + s * d_B;
        if (p.x() > -0.6 && p.x() < 0.9 && p.z() > 0.0 && p.z() < 1.3) z = s;
      }
      if (d_B.z() < 0) z = std::min(z, -o_B.z() / d_B.z());
      background[v * W + u] = std::isfinite(z) ? z : 0.0;
    }
  }
  // D415 depth noise: sigma = z^2 * subpixel / (f * baseline), 0.08 px subpixel, 55 mm baseline.
  const double noise_per_z2 = 0.08 / (demo.camera.fx_px * 0.055);

  const HandSide other = o.task_hand == HandSide::kRight ? HandSide::kLeft : HandSide::kRight;
  for (int k = 0; k < kFrames; ++k) {
    const Vector3d h_B = TruthAt(k);
    const Vector3d h_C = X_CB * h_B;
    const double z_plate = h_C.z() - kPlateAheadM;
    const Vector2d c_plate = h_C.head<2>() * z_plate / h_C.z();
    cv::Mat depth(H, W, CV_16UC1);
    for (int v = 0; v < H; ++v) {
      auto* row = depth.ptr<std::uint16_t>(v);
      for (int u = 0; u < W; ++u) {
        double z = background[v * W + u];
        const Vector2d on_plate = ray[v * W + u] * z_plate;
        if ((on_plate - c_plate).cwiseAbs().maxCoeff() <= kPlateHalfM &&
            (z == 0.0 || z_plate < z)) {
          z = z_plate;
        }
        if (!o.depth_valid || U(rng) < 0.02) z = 0.0;  // 2 % dropouts, as the D415's holes
        if (z > 0.0) z += noise_per_z2 * z * z * N(rng);
        row[u] = static_cast<std::uint16_t>(std::lround(std::max(z, 0.0) * 1000.0));
      }
    }
    demo.depth.push_back(depth);
    if (o.skipped.count(k)) continue;

    DetectionFrame f;
    f.frame = k;
    f.t_s = k / kFps;
    const bool in_contact = o.contact && k >= kContactBegin && k <= kContactEnd;
    // The task hand's box: the plate's corners through the camera, with detector noise.
    double x1 = INFINITY, y1 = INFINITY, x2 = -INFINITY, y2 = -INFINITY;
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const Vector3d corner(c_plate.x() + sx * kPlateHalfM, c_plate.y() + sy * kPlateHalfM,
                              z_plate);
        const Vector2d uv = *demo.camera.Project(corner);
        EXPECT_TRUE(demo.camera.InImage(uv)) << "frame " << k;
        x1 = std::min(x1, uv.x());
        y1 = std::min(y1, uv.y());
        x2 = std::max(x2, uv.x());
        y2 = std::max(y2, uv.y());
      }
    }
    HandDetection hand;
    hand.side = o.task_hand;
    hand.score = 0.85 + 0.14 * U(rng);
    hand.bbox_px = {x1 + o.box_noise_px * N(rng), y1 + o.box_noise_px * N(rng),
                    x2 + o.box_noise_px * N(rng), y2 + o.box_noise_px * N(rng)};
    const double flip = U(rng);
    hand.state =
        in_contact ? (flip < o.flicker ? ContactState::kNone : ContactState::kStationaryObject)
                   : (flip < o.false_contact ? ContactState::kPortableObject : ContactState::kNone);
    hand.offset = {0.004, 0.6, 0.8};
    if (o.wrist) {
      // The knuckle line (MANO z) along the handle axis the roll implies; fingers (MANO x) along
      // the approach; 3° of noise about each axis, as a monocular hand-pose estimate.
      const Axes g = GripperAxes(kTrueYaw, kTruePitch);
      const Vector3d knuckles = g.up * std::cos(o.roll_rad) - g.closing * std::sin(o.roll_rad);
      Matrix3d R_BH;
      R_BH << g.pointing, knuckles.cross(g.pointing), knuckles;
      const Vector3d noise(N(rng), N(rng), N(rng));
      const Matrix3d R_CH = RotationExp(3.0 * kDeg * noise) * X_CB.linear() * R_BH;
      hand.wrist_axis_angle_C = RotationLog(R_CH);
    }
    if (o.hands && U(rng) >= o.missed) f.hands.push_back(hand);
    // A spurious, low-scored hand of the same side somewhere else: below min_hand_score.
    if (o.hands && U(rng) < 0.1) {
      HandDetection ghost = hand;
      ghost.score = 0.3;
      ghost.bbox_px = {400, 60, 450, 110};
      ghost.state = ContactState::kStationaryObject;
      ghost.wrist_axis_angle_C.reset();
      f.hands.push_back(ghost);
    }
    // The other hand rests at the person's side, touching their own body.
    if (o.hands && U(rng) < 0.6) {
      HandDetection rest;
      rest.side = other;
      rest.score = 0.9;
      rest.bbox_px = {60, 300, 110, 360};
      rest.state = U(rng) < o.other_contact ? ContactState::kPortableObject : ContactState::kSelf;
      f.hands.push_back(rest);
    }
    if (in_contact) f.objects.push_back({{x1 - 20, y1 - 10, x2 + 20, y2 + 10}, 0.8});
    demo.detections.frames.push_back(f);
  }
  return demo;
}

const Demo& DefaultDemo() {
  static const Demo demo = MakeDemo({});
  return demo;
}

const HumanPrior& DefaultPrior() {
  static const HumanPrior prior =
      ExtractHumanPrior(DefaultDemo().detections, DefaultDemo().DepthSource(), DefaultDemo().camera,
                        DefaultDemo().X_BC);
  return prior;
}

// The message of the invalid_argument ExtractHumanPrior throws on a demo, or "" when none.
std::string Error(const Demo& demo, const PriorOptions& options = {}) {
  try {
    ExtractHumanPrior(demo.detections, demo.DepthSource(), demo.camera, demo.X_BC, options);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// The truth at the extracted frames: the grasp centre at t_interaction and t_end, and half way
// along the pull (a straight line, so the arc-length midpoint is the chord's midpoint).
void ExpectWaypointsNearTruth(const HumanPrior& p, const char* what) {
  // Tolerance: 2 cm (the brief's). Expected errors are a few mm: the box centre is noisy by
  // ~1.4 px (~3 mm at 1.4 m) per frame before the 5-frame median, depth by ~5 mm per pixel before
  // the median over ~300 pixels, and a frame of error in t moves the (slow, minimum-jerk) hand by
  // < 5 mm near the ends of the contact.
  const Vector3d mid = 0.5 * (kHandle + kOpen);
  const double e_int = (p.h_interaction_B - kHandle).norm();
  const double e_mid = (p.h_mid_B - mid).norm();
  const double e_end = (p.h_end_B - kOpen).norm();
  std::printf(
      "[%s] waypoint errors: interaction %.1f mm, mid %.1f mm, end %.1f mm; frames %d..%d "
      "(truth %d..%d); yaw %.2f deg, pitch %.2f deg (truth %.2f), roll %.2f deg\n",
      what, e_int * 1e3, e_mid * 1e3, e_end * 1e3, p.frame_interaction, p.frame_end, kContactBegin,
      kContactEnd, p.yaw_rad / kDeg, p.pitch_rad / kDeg, kTruePitch / kDeg, p.roll_rad / kDeg);
  EXPECT_LT(e_int, 0.02) << p.h_interaction_B.transpose();
  EXPECT_LT(e_mid, 0.02) << p.h_mid_B.transpose();
  EXPECT_LT(e_end, 0.02) << p.h_end_B.transpose();
  EXPECT_LE(std::abs(p.frame_interaction - kContactBegin), 2);
  EXPECT_LE(std::abs(p.frame_end - kContactEnd), 2);
}

TEST(PriorTest, ExtractsTheDemonstratedWaypoints) {
  const HumanPrior& p = DefaultPrior();
  ExpectWaypointsNearTruth(p, "default demo");
  EXPECT_EQ(p.hand, HandSide::kRight);
  EXPECT_NEAR(p.t_interaction_s, p.frame_interaction / kFps, 1e-12);
  EXPECT_NEAR(p.t_end_s, p.frame_end / kFps, 1e-12);
  EXPECT_GT(p.t_mid_s, p.t_interaction_s);
  EXPECT_LT(p.t_mid_s, p.t_end_s);
  // A drawer pull approached along -y of B, from above. The approach comes from the last 10 cm
  // of the reach, known to ~2-3 mm per end: 3° covers it. The yaw and pitch come from the
  // cabinet's front (normal +y of B: yaw 0, pitch 0), fitted to ~2,000 points with 1-5 mm of
  // noise each: 1° covers it.
  EXPECT_TRUE(p.approach_from_track);
  EXPECT_NEAR(std::atan2(p.approach_B.x(), -p.approach_B.y()), kTrueYaw, 3 * kDeg);
  EXPECT_NEAR(std::asin(p.approach_B.z()), kTruePitch, 3 * kDeg);
  EXPECT_EQ(p.orientation_from, "surface");
  EXPECT_GT(p.surface_inliers, 500);
  EXPECT_NEAR(p.surface_normal_B.y(), 1.0, 1e-3) << p.surface_normal_B.transpose();
  EXPECT_NEAR(p.yaw_rad, 0.0, 1 * kDeg);
  EXPECT_NEAR(p.pitch_rad, 0.0, 1 * kDeg);
  EXPECT_FALSE(p.roll_from_wrist);
  EXPECT_EQ(p.roll_rad, 0.0);
  // A handle held: contact in ~88 % of the detected frames of the segment (12 % flicker).
  EXPECT_TRUE(p.grasp);
  EXPECT_GT(p.grasp_contact_fraction, 0.7);
  // Ψ is the named parts.
  const twin::Psi& psi = p.psi;
  EXPECT_EQ(psi.w_interaction(), p.h_interaction_B);
  EXPECT_EQ(psi.w_mid(), p.h_mid_B);
  EXPECT_EQ(psi.w_end(), p.h_end_B);
  EXPECT_EQ(psi.yaw_rad(), p.yaw_rad);
  EXPECT_EQ(psi.pitch_rad(), p.pitch_rad);
  EXPECT_EQ(psi.roll_rad(), p.roll_rad);
  EXPECT_TRUE(psi.gripper_closed());
}

TEST(PriorTest, OrientationFromTheApproachWhenAskedOrWithoutASurface) {
  // Without the surface heuristic, the yaw and pitch are the approach's (3°: as above).
  PriorOptions options;
  options.orientation_from_surface = false;
  const HumanPrior a = ExtractHumanPrior(DefaultDemo().detections, DefaultDemo().DepthSource(),
                                         DefaultDemo().camera, DefaultDemo().X_BC, options);
  EXPECT_EQ(a.orientation_from, "approach");
  EXPECT_NEAR(a.yaw_rad, kTrueYaw, 3 * kDeg);
  EXPECT_NEAR(a.pitch_rad, kTruePitch, 3 * kDeg);
  // A surface too steep to be a front (the limit below its 0° tilt) falls back to the approach.
  options.orientation_from_surface = true;
  options.surface_max_tilt_rad = 1e-6;
  const HumanPrior b = ExtractHumanPrior(DefaultDemo().detections, DefaultDemo().DepthSource(),
                                         DefaultDemo().camera, DefaultDemo().X_BC, options);
  EXPECT_EQ(b.orientation_from, "approach");
  EXPECT_TRUE(b.surface_normal_B.allFinite());
  EXPECT_NEAR(b.pitch_rad, kTruePitch, 3 * kDeg);
}

TEST(PriorTest, TrackCoversEveryFrame) {
  const HumanPrior& p = DefaultPrior();
  ASSERT_EQ(p.track.size(), static_cast<size_t>(kFrames));
  int detected = 0;
  for (int k = 0; k < kFrames; ++k) {
    const PriorTrackSample& s = p.track[k];
    EXPECT_EQ(s.frame, k);
    // Frames 20 and 21 have no line: their time is interpolated, and the hand is not detected.
    EXPECT_NEAR(s.t_s, k / kFps, 1e-12) << k;
    if (k == 20 || k == 21) {
      EXPECT_FALSE(s.detected);
    }
    detected += s.detected;
    EXPECT_EQ(s.detected, s.centre_px.allFinite()) << k;
    EXPECT_EQ(s.detected, s.state >= 0) << k;
    // Every gap is short: after the median and the filling the track is complete, and within
    // 2 cm of the truth everywhere (the same error budget as the waypoints).
    ASSERT_TRUE(s.p_BH.allFinite()) << k;
    EXPECT_LT((s.p_BH - TruthAt(k)).norm(), 0.02) << k;
    EXPECT_GE(s.contact, 0.0);
    EXPECT_LE(s.contact, 1.0);
  }
  EXPECT_GT(detected, 70);
}

TEST(PriorTest, FromFilesMatchesInMemory) {
  const Demo& demo = DefaultDemo();
  const fs::path dir = whirl::testing::UniqueTempPath("whirl_prior_files");
  fs::remove_all(dir);
  fs::create_directories(dir / "depth");
  for (int k = 0; k < kFrames; ++k)
    ASSERT_TRUE(cv::imwrite(FramePath(dir / "depth", k).string(), demo.depth[k]));
  SaveDetectionsJsonl(demo.detections, dir / "detections.jsonl");
  calibration::SaveCameraYaml(demo.camera, dir / "camera.yaml");
  calibration::CalibrationResult cal;
  cal.X_BC = demo.X_BC;
  cal.X_MT = Pose::Identity();
  cal.camera = demo.camera;
  cal.stddev_translation_m = Vector3d::Constant(0.002);
  cal.stddev_rotation_rad = Vector3d::Constant(0.002);
  calibration::SaveCalibrationYaml(cal, dir / "calibration.yaml");

  const HumanPrior p = ExtractHumanPriorFromFiles(dir / "detections.jsonl", dir / "depth",
                                                  dir / "camera.yaml", dir / "calibration.yaml");
  // The files hold the same data, X_BC and the intrinsics rounded to 10 digits: ~1e-10 m.
  for (int i = 0; i < twin::kPsiSize; ++i)
    EXPECT_NEAR(p.psi.v[i], DefaultPrior().psi.v[i], 1e-8) << i;
  EXPECT_EQ(p.frame_interaction, DefaultPrior().frame_interaction);

  // A depth frame missing: the error names the PNG and the detections line that needs it.
  const int frame = 40;
  int line = 0;
  for (size_t i = 0; i < demo.detections.frames.size(); ++i) {
    if (demo.detections.frames[i].frame == frame) line = static_cast<int>(i) + 1;
  }
  fs::remove(FramePath(dir / "depth", frame));
  try {
    ExtractHumanPriorFromFiles(dir / "detections.jsonl", dir / "depth", dir / "camera.yaml",
                               dir / "calibration.yaml");
    ADD_FAILURE() << "no error for a missing depth frame";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(FramePath(dir / "depth", frame).string()), std::string::npos) << m;
    EXPECT_NE(m.find("depth frame not found"), std::string::npos) << m;
    EXPECT_NE(m.find("detections.jsonl:" + std::to_string(line)), std::string::npos) << m;
  }
  // An 8-bit PNG in its place.
  ASSERT_TRUE(cv::imwrite(FramePath(dir / "depth", frame).string(),
                          cv::Mat(480, 640, CV_8UC1, cv::Scalar(9))));
  try {
    ExtractHumanPriorFromFiles(dir / "detections.jsonl", dir / "depth", dir / "camera.yaml",
                               dir / "calibration.yaml");
    ADD_FAILURE() << "no error for an 8-bit depth frame";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("16-bit"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(PriorTest, LeftHandIsChosenWhenItDoesTheTask) {
  DemoOptions o;
  o.task_hand = HandSide::kLeft;
  o.seed = 8;
  const Demo demo = MakeDemo(o);
  const HumanPrior p =
      ExtractHumanPrior(demo.detections, demo.DepthSource(), demo.camera, demo.X_BC);
  EXPECT_EQ(p.hand, HandSide::kLeft);
  ExpectWaypointsNearTruth(p, "left hand");
}

TEST(PriorTest, OtherSeedsAndNoise) {
  // More flicker, more missed frames and noisier boxes than the default, over several seeds.
  for (std::uint64_t seed : {21u, 22u, 23u}) {
    DemoOptions o;
    o.seed = seed;
    o.flicker = 0.2;
    o.missed = 0.15;
    o.box_noise_px = 3.0;
    const Demo demo = MakeDemo(o);
    const HumanPrior p =
        ExtractHumanPrior(demo.detections, demo.DepthSource(), demo.camera, demo.X_BC);
    ExpectWaypointsNearTruth(p, ("seed " + std::to_string(seed)).c_str());
    EXPECT_NEAR(p.yaw_rad, kTrueYaw, 3 * kDeg);
  }
}

TEST(PriorTest, RollFromTheWristOrientation) {
  for (double roll : {0.4, -1.2}) {
    DemoOptions o;
    o.wrist = true;
    o.roll_rad = roll;
    const Demo demo = MakeDemo(o);
    const HumanPrior p =
        ExtractHumanPrior(demo.detections, demo.DepthSource(), demo.camera, demo.X_BC);
    std::printf("[wrist] roll %.2f deg (truth %.2f deg)\n", p.roll_rad / kDeg, roll / kDeg);
    EXPECT_TRUE(p.roll_from_wrist);
    // 3° of noise per frame averaged over ~26 frames, and the ~1° error of the estimated yaw and
    // pitch: 3° of tolerance.
    EXPECT_NEAR(p.roll_rad, roll, 3 * kDeg) << roll;
    EXPECT_EQ(p.psi.roll_rad(), p.roll_rad);
  }
}

TEST(PriorTest, GraspFractionDecidesTheGripper) {
  const Demo& demo = DefaultDemo();
  PriorOptions o;
  o.grasp_fraction = 0.99;  // more than the flicker leaves
  const HumanPrior p =
      ExtractHumanPrior(demo.detections, demo.DepthSource(), demo.camera, demo.X_BC, o);
  EXPECT_FALSE(p.grasp);
  EXPECT_EQ(p.psi.v[12], 0.0);
  EXPECT_EQ(p.grasp_contact_fraction, DefaultPrior().grasp_contact_fraction);
}

TEST(PriorTest, ForcedHandIsUsed) {
  PriorOptions o;
  o.hand = HandChoice::kRight;
  const Demo& demo = DefaultDemo();
  const HumanPrior p =
      ExtractHumanPrior(demo.detections, demo.DepthSource(), demo.camera, demo.X_BC, o);
  EXPECT_EQ(p.psi.v, DefaultPrior().psi.v);
}

// ---- Bad input: each refused with a message that says what is wrong. ----

TEST(PriorErrorTest, EmptyDetections) {
  Demo demo = DefaultDemo();
  demo.detections.frames.clear();
  EXPECT_NE(Error(demo).find("holds no frames"), std::string::npos) << Error(demo);
}

TEST(PriorErrorTest, HandNeverDetected) {
  DemoOptions o;
  o.hands = false;
  const std::string e = Error(MakeDemo(o));
  EXPECT_NE(e.find("no hand detected"), std::string::npos) << e;
}

TEST(PriorErrorTest, NoContactEver) {
  DemoOptions o;
  o.contact = false;
  o.false_contact = 0.0;
  o.other_contact = 0.0;
  const std::string e = Error(MakeDemo(o));
  EXPECT_NE(e.find("no contact ever"), std::string::npos) << e;
}

TEST(PriorErrorTest, ForcedHandThatNeverTouches) {
  DemoOptions o;
  o.other_contact = 0.0;
  PriorOptions p;
  p.hand = HandChoice::kLeft;
  const std::string e = Error(MakeDemo(o), p);
  EXPECT_NE(e.find("no contact ever: the left hand"), std::string::npos) << e;
}

TEST(PriorErrorTest, FlickerAloneIsNoInteraction) {
  // Scattered false contacts (10 % of frames) but no real one: no segment of 5 frames.
  DemoOptions o;
  o.contact = false;
  o.false_contact = 0.1;
  const std::string e = Error(MakeDemo(o));
  EXPECT_NE(e.find("no contact segment"), std::string::npos) << e;
}

TEST(PriorErrorTest, NoValidDepthAtContact) {
  DemoOptions o;
  o.depth_valid = false;
  const std::string e = Error(MakeDemo(o));
  EXPECT_NE(e.find("no valid depth in the R hand's box"), std::string::npos) << e;
  EXPECT_NE(e.find("t_interaction"), std::string::npos) << e;
}

TEST(PriorErrorTest, DepthOfTheWrongSize) {
  const Demo& demo = DefaultDemo();
  const DepthForFrame small = [](int) { return cv::Mat(240, 320, CV_16UC1, cv::Scalar(1000)); };
  try {
    ExtractHumanPrior(demo.detections, small, demo.camera, demo.X_BC);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("640x480"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("frame 0"), std::string::npos) << e.what();
  }
}

TEST(PriorErrorTest, InvalidOptionsAreNamed) {
  PriorOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.sg_window_frames = 8;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("sg_window_frames"), std::string::npos) << why;
  EXPECT_NE(Error(DefaultDemo(), o).find("sg_window_frames"), std::string::npos);
  o = {};
  o.depth_percentile = 1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("depth_percentile"), std::string::npos) << why;
}

// ---- The depth heuristic on its own. ----

TEST(HandSurfaceDepthTest, NearestClusterIgnoresBackgroundAndOutliers) {
  // A 100 x 100 px box: its central 50 x 50 px hold the hand at 1.000 m on the left 60 % and the
  // wall at 1.500 m on the right, with 3 % of pixels 0.35 m (flying pixels, dust) and 5 % holes.
  cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(1500));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> N(0.0, 3.0);  // mm
  for (int v = 100; v < 200; ++v) {
    for (int u = 200; u < 300; ++u) {
      double z = u < 260 ? 1000 + N(rng) : 1500 + N(rng);
      const double r = U(rng);
      if (r < 0.03)
        z = 350;
      else if (r < 0.08)
        z = 0;
      depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(z));
    }
  }
  const auto z = HandSurfaceDepthM(depth, {200, 100, 299, 199}, {});
  ASSERT_TRUE(z);
  // The hand's 3 mm noise over ~1400 pixels, and the cluster starting at the 10th percentile
  // (a bias of ~0.1 sigma): 1 mm.
  EXPECT_NEAR(*z, 1.0, 0.001);
  // No valid depth at all: no measurement.
  const cv::Mat holes(480, 640, CV_16UC1, cv::Scalar(0));
  EXPECT_FALSE(HandSurfaceDepthM(holes, {200, 100, 299, 199}, {}));
  // A box partly outside the image is clipped.
  EXPECT_TRUE(HandSurfaceDepthM(depth, {600, 440, 700, 520}, {}));
  EXPECT_THROW(HandSurfaceDepthM(cv::Mat(480, 640, CV_8UC1), {200, 100, 299, 199}, {}),
               std::invalid_argument);
}

// ---- prior.yaml ----

class PriorYamlTest : public ::testing::Test {
 protected:
  fs::path path_;
  void SetUp() override {
    path_ = whirl::testing::UniqueTempPath("whirl_prior_yaml") / "prior.yaml";
    fs::remove_all(path_.parent_path());
    SavePriorYaml(DefaultPrior(), path_);
  }
  void TearDown() override { fs::remove_all(path_.parent_path()); }
  std::string Read() {
    std::ifstream f(path_);
    return {std::istreambuf_iterator<char>(f), {}};
  }
  void Write(const std::string& text) { std::ofstream(path_) << text; }
  std::string Error() {
    try {
      LoadPriorPsi(path_);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(PriorYamlTest, RoundTrip) {
  const twin::Psi psi = LoadPriorPsi(path_);
  // 12 significant digits on values below 10: 1e-11.
  for (int i = 0; i < twin::kPsiSize; ++i)
    EXPECT_NEAR(psi.v[i], DefaultPrior().psi.v[i], 1e-11) << i;
  const std::string text = Read();
  for (const char* key :
       {"psi:", "w_interaction:", "w_mid:", "w_end:", "yaw_pitch_roll:", "gripper: 1",
        "t_interaction:", "t_end:", "frame_interaction:", "frame_end:", "hand: R"}) {
    EXPECT_NE(text.find(key), std::string::npos) << key << "\n" << text;
  }
}

TEST_F(PriorYamlTest, MissingPsiIsNamed) {
  Write(std::regex_replace(Read(), std::regex("psi: [^\n]*\n"), ""));
  EXPECT_NE(Error().find("missing field 'psi'"), std::string::npos) << Error();
}

TEST_F(PriorYamlTest, ShortPsiIsNamed) {
  Write(std::regex_replace(Read(), std::regex("psi: \\[[^,]*, "), "psi: ["));
  const std::string e = Error();
  EXPECT_NE(e.find(path_.string()), std::string::npos) << e;
  EXPECT_NE(e.find("'psi'"), std::string::npos) << e;
}

TEST_F(PriorYamlTest, NonNumberIsNamed) {
  Write(std::regex_replace(Read(), std::regex("psi: \\[[^,]*, "), "psi: [abc, "));
  EXPECT_NE(Error().find("'psi' holds a value that is not a number"), std::string::npos) << Error();
}

TEST_F(PriorYamlTest, EditedPartThatDisagreesIsNamed) {
  Write(std::regex_replace(Read(), std::regex("w_mid: \\[[^\\]]*\\]"), "w_mid: [0, 0, 0]"));
  const std::string e = Error();
  EXPECT_NE(e.find("'w_mid' disagrees with 'psi'"), std::string::npos) << e;
  // Without the named parts psi alone is read.
  Write("psi: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1]\n");
  EXPECT_TRUE(LoadPriorPsi(path_).gripper_closed());
}

TEST_F(PriorYamlTest, MissingFileAndInvalidYaml) {
  Write("psi: [1, 2\n");
  EXPECT_NE(Error().find("invalid YAML"), std::string::npos) << Error();
  fs::remove(path_);
  EXPECT_NE(Error().find("file not found"), std::string::npos) << Error();
}

}  // namespace
}  // namespace whirl::prior
