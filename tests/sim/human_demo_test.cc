#include "whirl/sim/human_demo.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "test_tmp.h"
#include "whirl/calibration/camera_to_base.h"

namespace whirl::sim {
namespace {

using Eigen::Vector3d;

std::filesystem::path TasksDir() {
  return std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/tasks";
}

Task LoadTask(const std::string& name) { return LoadTaskYaml(TasksDir() / (name + ".yaml")); }

// The task with its camera scaled to `width` px (the same view, fewer pixels: faster renders).
Task WithSmallCamera(Task task, int width) {
  calibration::CameraModel& c = task.camera;
  const double s = static_cast<double>(width) / c.width_px;
  c.height_px = static_cast<int>(std::lround(c.height_px * s));
  c.width_px = width;
  c.fx_px *= s;
  c.fy_px *= s;
  c.cx_px = (c.cx_px + 0.5) * s - 0.5;
  c.cy_px = (c.cy_px + 0.5) * s - 0.5;
  return task;
}

nlohmann::json Parse(const std::string& line) { return nlohmann::json::parse(line); }

// The projection of the grasp centre of frame `i` (px).
Eigen::Vector2d GraspPixel(const SimulatedHumanDemo& demo, int i) {
  const auto uv = demo.camera().Project(demo.truth().X_BC_true.inverse() * demo.truth().p_BG[i]);
  EXPECT_TRUE(uv.has_value());
  return uv.value_or(Eigen::Vector2d(NAN, NAN));
}

bool BoxContains(const nlohmann::json& bbox, const Eigen::Vector2d& p) {
  return p.x() >= bbox[0].get<double>() && p.x() <= bbox[2].get<double>() &&
         p.y() >= bbox[1].get<double>() && p.y() <= bbox[3].get<double>();
}

int CountLabel(const cv::Mat& label, std::uint16_t value) {
  return cv::countNonZero(label == value);
}

// Binomial tolerance: 4 standard deviations of a fraction of n trials at probability p (a false
// failure about once in 16,000 runs).
double Binomial4Sigma(double p, int n) { return 4.0 * std::sqrt(p * (1.0 - p) / n); }

TEST(SimHumanOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(SimHumanOptions{}.IsValid(&why)) << why;
  EXPECT_TRUE(SimDetectorOptions{}.IsValid(&why)) << why;
}

TEST(SimHumanOptions, IsValidNamesTheBadField) {
  struct Case {
    std::function<void(SimHumanOptions&)> change;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](SimHumanOptions& o) { o.fps = 0.0; }, "fps"},
      {[](SimHumanOptions& o) { o.hand = "X"; }, "hand"},
      {[](SimHumanOptions& o) { o.duration_s = -1.0; }, "duration_s"},
      {[](SimHumanOptions& o) { o.calibration_error_m = -0.1; }, "calibration_error_m"},
      {[](SimHumanOptions& o) { o.calibration_error_rad = NAN; }, "calibration_error_rad"},
      {[](SimHumanOptions& o) { o.camera.dropout_fraction = 2.0; }, "camera.dropout_fraction"},
      {[](SimHumanOptions& o) { o.detector.box_noise_fraction = 0.9; },
       "detector.box_noise_fraction"},
      {[](SimHumanOptions& o) { o.detector.miss_probability = 1.5; }, "detector.miss_probability"},
      {[](SimHumanOptions& o) { o.detector.min_visible_fraction = -0.1; },
       "detector.min_visible_fraction"},
      {[](SimHumanOptions& o) { o.detector.state_flicker = NAN; }, "detector.state_flicker"},
      {[](SimHumanOptions& o) { o.detector.contact_lag_frames = -1; },
       "detector.contact_lag_frames"},
      {[](SimHumanOptions& o) { o.detector.side_error = 1.1; }, "detector.side_error"},
      {[](SimHumanOptions& o) { o.detector.wrist_noise_rad = -0.2; }, "detector.wrist_noise_rad"},
      {[](SimHumanOptions& o) { o.segmenter.mask_resolution = 1; }, "segmenter.mask_resolution"},
      {[](SimHumanOptions& o) { o.segmenter.box_noise_fraction = -0.1; },
       "segmenter.box_noise_fraction"},
      {[](SimHumanOptions& o) { o.segmenter.miss_probability = NAN; },
       "segmenter.miss_probability"},
      {[](SimHumanOptions& o) { o.segmenter.min_pixels = -5; }, "segmenter.min_pixels"},
  };
  for (const Case& c : cases) {
    SimHumanOptions o;
    c.change(o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << c.field;
    EXPECT_NE(why.find(c.field), std::string::npos) << why;
  }
}

TEST(SimHuman, InvalidOptionsAndShortVideosThrowNamingTheTaskFile) {
  const Task task = LoadTask("drawer_a");
  SimHumanOptions o;
  o.fps = -3.0;
  try {
    SimulatedHumanDemo demo(task, o);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("drawer_a.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fps"), std::string::npos) << e.what();
  }
  o = SimHumanOptions{};
  o.duration_s = 3.0;
  try {
    SimulatedHumanDemo demo(task, o);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("drawer_a.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("too short"), std::string::npos) << e.what();
  }
  const SimulatedHumanDemo demo(task);
  EXPECT_THROW(demo.Frame(-1), std::invalid_argument);
  EXPECT_THROW(demo.Frame(demo.num_frames()), std::invalid_argument);
}

// The truth of every shipped task, from the plan alone (nothing is rendered).
TEST(SimHuman, TruthIsConsistentForEveryShippedTask) {
  for (const Task& task : LoadTasks(TasksDir())) {
    SCOPED_TRACE(task.name);
    const SimulatedHumanDemo demo(task);
    const HumanDemoTruth& t = demo.truth();
    ASSERT_EQ(t.num_frames, static_cast<int>(std::lround(task.demo.duration_s * 30.0)));
    EXPECT_EQ(t.hand, task.demo.hand);
    EXPECT_EQ(t.seed, task.demo.seed);
    // Where the fist took the handle: its grasp point plus the offset along the bar (1 mm: the
    // fist does not move during the first dwell, so this is exact up to rounding).
    EXPECT_LT(
        (t.h_interaction_B - (HandlePosition_B(task, t.object_start) + t.grasp_offset_B)).norm(),
        1e-3);
    EXPECT_LE(t.grasp_offset_B.norm(), 0.05 + 1e-9);
    // The object ends beyond the success position, within the joint's limits.
    const twin::Joint& joint = task.kitchen.joints()[task.kitchen.JointIndex(task.object_joint)];
    EXPECT_TRUE(IsSuccess(task, t.object_end)) << t.object_end;
    EXPECT_GE(t.object_end, joint.lower);
    EXPECT_LE(t.object_end, joint.upper);
    EXPECT_DOUBLE_EQ(t.object_q.front(), t.object_start);
    EXPECT_DOUBLE_EQ(t.object_q.back(), t.object_end);
    // Contact exactly from frame_interaction to frame_end; the object moves only then.
    ASSERT_LT(t.frame_interaction, t.frame_end);
    for (int i = 0; i < t.num_frames; ++i) {
      EXPECT_EQ(t.in_contact[i], i >= t.frame_interaction && i <= t.frame_end) << i;
      if (i < t.frame_interaction) {
        EXPECT_DOUBLE_EQ(t.object_q[i], t.object_start);
      }
      if (i > t.frame_end) {
        EXPECT_DOUBLE_EQ(t.object_q[i], t.object_end);
      }
      if (i > 0) {
        // No jumps: a hand moves less than 10 cm in 1/30 s (3 m/s).
        EXPECT_LT((t.p_BG[i] - t.p_BG[i - 1]).norm(), 0.10) << i;
        EXPECT_GE(std::abs(t.object_q[i] - t.object_start),
                  std::abs(t.object_q[i - 1] - t.object_start) - 1e-12);
      }
      // While holding, the fist keeps its place on the handle (a rigid offset keeps its length).
      if (t.in_contact[i]) {
        EXPECT_NEAR((t.p_BG[i] - HandlePosition_B(task, t.object_q[i])).norm(),
                    t.grasp_offset_B.norm(), 1e-9);
      }
    }
    EXPECT_DOUBLE_EQ(t.t_interaction_s, t.frame_interaction / 30.0);
    EXPECT_DOUBLE_EQ(t.t_end_s, t.frame_end / 30.0);
    EXPECT_GT(t.t_mid_s, t.t_interaction_s);
    EXPECT_LT(t.t_mid_s, t.t_end_s);
    EXPECT_LT((t.h_end_B - t.p_BG[t.frame_end]).norm(), 1e-12);
    // h_mid is half way along the path (arc length): the frames' polyline, interpolated to
    // t_mid, agrees within 2 % (the polyline cuts the arc's corners by less than that).
    double arc_to_mid = 0.0, arc = 0.0;
    for (int i = t.frame_interaction + 1; i <= t.frame_end; ++i) {
      const double step = (t.p_BG[i] - t.p_BG[i - 1]).norm();
      arc_to_mid += step * std::clamp(t.t_mid_s * 30.0 - (i - 1), 0.0, 1.0);
      arc += step;
    }
    EXPECT_NEAR(arc_to_mid / arc, 0.5, 0.02);
    // The hand's rotation: a rotation whose z (the knuckle line) is the knuckle axis, across the
    // front's outward normal (a bar along the front, or a knob taken level).
    const Eigen::Matrix3d& R = t.R_BH_interaction;
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-9);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-9);
    EXPECT_LT((R.col(2) - t.knuckle_axis_B).norm(), 1e-12);
    const Vector3d n_out_B = task.X_WB.linear().transpose() *
                             HandlePose_W(task, t.object_start).linear() * Vector3d::UnitY();
    EXPECT_LT(std::abs(t.knuckle_axis_B.dot(n_out_B)), 1e-9);
    // The final approach: the last 10 cm run straight towards the handle, within 30 degrees of
    // its outward normal (the deviation is at most 20 degrees about each of two axes).
    int far = t.frame_interaction;
    while (far > 0 && (t.p_BG[far] - t.h_interaction_B).norm() < 0.10) --far;
    const Vector3d came_from = (t.p_BG[far] - t.h_interaction_B).normalized();
    EXPECT_GT(came_from.dot(n_out_B), std::cos(30.0 * M_PI / 180.0));
    // The person is out of the picture at the start and the end; the hand is in view for
    // about the action (6-9 s of it, here 4-12 s to allow for the walk in and out).
    EXPECT_FALSE(t.in_view.front());
    EXPECT_FALSE(t.in_view.back());
    const int in_view = static_cast<int>(std::count(t.in_view.begin(), t.in_view.end(), true));
    EXPECT_GT(in_view, 4 * 30);
    EXPECT_LT(in_view, 12 * 30);
    for (int i = t.frame_interaction; i <= t.frame_end; ++i) EXPECT_TRUE(t.in_view[i]) << i;
    // calibration.yaml's X_BC: the truth moved by a few mm and mrad.
    EXPECT_LT((t.X_BC_written.translation() - t.X_BC_true.translation()).norm(), 0.02);
    EXPECT_LT(RotationAngleBetween(t.X_BC_written.linear(), t.X_BC_true.linear()),
              0.01);
  }
}

TEST(SimHuman, KnuckleLineFollowsTheBar) {
  // kitchen_a: the drawer's bar runs along x of W (= B here), the door's is vertical.
  const SimulatedHumanDemo drawer(LoadTask("drawer_a"));
  EXPECT_GT(std::abs(drawer.truth().knuckle_axis_B.x()), 1.0 - 1e-9);
  const SimulatedHumanDemo door(LoadTask("door_a"));
  EXPECT_GT(std::abs(door.truth().knuckle_axis_B.z()), 1.0 - 1e-9);
  // Overhand on a horizontal bar: the palm normal (y of H) points down.
  EXPECT_LT(drawer.truth().R_BH_interaction.col(1).z(), 0.0);
}

TEST(SimHuman, SameSeedSameFramesOtherSeedOtherDemonstration) {
  const Task task = WithSmallCamera(LoadTask("drawer_a"), 320);
  SimHumanOptions o;
  o.seed = 11;
  const SimulatedHumanDemo a(task, o), b(task, o);
  const int i = (a.truth().frame_interaction + a.truth().frame_end) / 2;
  const HumanDemoFrame fa = a.Frame(i), fb = b.Frame(i);
  EXPECT_EQ(prior::DetectionsJsonLine(fa.detections), prior::DetectionsJsonLine(fb.detections));
  EXPECT_EQ(cv::countNonZero(fa.rgbd.depth_mm != fb.rgbd.depth_mm), 0);
  EXPECT_EQ(cv::norm(fa.rgbd.colour_bgr, fb.rgbd.colour_bgr, cv::NORM_INF), 0.0);
  // The depth noise is drawn per frame: the next frame's noise differs where nothing moved.
  const HumanDemoFrame next = a.Frame(i + 1);
  EXPECT_GT(cv::countNonZero(next.rgbd.depth_mm != fa.rgbd.depth_mm), 1000);
  o.seed = 12;
  const SimulatedHumanDemo c(task, o);
  EXPECT_GT((c.truth().h_interaction_B - a.truth().h_interaction_B).norm() +
                std::abs(c.truth().t_interaction_s - a.truth().t_interaction_s),
            1e-3);
  EXPECT_NE(prior::DetectionsJsonLine(c.Frame(i).detections), prior::DetectionsJsonLine(fa.detections));
}

// Frame(i, false) skips frames without a hand in view, and gives the detections the rendered
// frame gives, at every frame of a whole demonstration (a 160 px camera keeps this fast).
TEST(SimHuman, SkippingFramesWithoutHandsChangesNoDetection) {
  const Task task = WithSmallCamera(LoadTask("door_a"), 160);
  const SimulatedHumanDemo demo(task);
  int skipped = 0;
  for (int i = 0; i < demo.num_frames(); ++i) {
    const HumanDemoFrame quick = demo.Frame(i, false);
    const HumanDemoFrame full = demo.Frame(i, true);
    ASSERT_EQ(prior::DetectionsJsonLine(quick.detections), prior::DetectionsJsonLine(full.detections)) << i;
    EXPECT_EQ(quick.frame, i);
    EXPECT_DOUBLE_EQ(quick.t_s, i / 30.0);
    if (quick.rgbd.depth_mm.empty()) {
      ++skipped;
      EXPECT_TRUE(Parse(prior::DetectionsJsonLine(quick.detections))["hands"].empty()) << i;
      // Skipped only when no pixel of either hand (or forearm) is in the image.
      EXPECT_EQ(CountLabel(full.rgbd.label, kLabelHand), 0) << i;
      EXPECT_EQ(CountLabel(full.rgbd.label, kLabelOtherHand), 0) << i;
    }
  }
  EXPECT_GT(skipped, demo.num_frames() / 2);
}

TEST(SimHuman, TheHandIsSeenHoldingTheHandle) {
  const Task task = LoadTask("drawer_a");
  SimHumanOptions o;
  o.detector.side_error = 0.0;
  const SimulatedHumanDemo demo(task, o);
  const HumanDemoTruth& t = demo.truth();
  int frames = 0, detected = 0, contains = 0;
  for (int i = t.frame_interaction; i <= t.frame_end; i += 4) {
    const HumanDemoFrame f = demo.Frame(i);
    ++frames;
    // A fist of 7.5-9 cm at 1.3 m: a few thousand pixels, and the moving part's too.
    EXPECT_GT(CountLabel(f.rgbd.label, kLabelHand), 1000) << i;
    EXPECT_GT(CountLabel(f.rgbd.label, kLabelObject), 1000) << i;
    const Eigen::Vector2d g = GraspPixel(demo, i);
    const nlohmann::json j = Parse(prior::DetectionsJsonLine(f.detections));
    EXPECT_EQ(j["frame"].get<int>(), i);
    for (const auto& h : j["hands"]) {
      if (h["side"] != "R") continue;
      ++detected;
      contains += BoxContains(h["bbox"], g);
    }
    // 100DOH's object box: the moving part, listed while the hand holds it.
    EXPECT_EQ(j["objects"].size(), 1u) << i;
  }
  ASSERT_GT(detected, frames / 2);
  // The grasp centre lies inside the fist, at least 2 cm (some 10 px) from the box's edges;
  // the box's edges move by 5 % of its 50-70 px (3 px) per frame: almost always inside.
  EXPECT_GE(contains, 0.9 * detected);
}

// The detector's noise has the statistics its options give: over the frames of three
// demonstrations in which the hand surely holds the handle (after the longest onset lag).
TEST(SimHuman, DetectorNoiseHasTheStatisticsOfItsOptions) {
  const Task task = WithSmallCamera(LoadTask("drawer_a"), 320);
  SimHumanOptions o;
  o.detector.other_hand = false;  // every hand in a line is the demonstrating one
  o.detector.miss_probability = 0.2;
  o.detector.state_flicker = 0.25;
  o.detector.side_error = 0.2;
  int frames = 0, missed = 0, detected = 0, wrong_state = 0, wrong_side = 0;
  int far_detected = 0, far_contact_state = 0;
  std::vector<double> edge_errors;
  for (std::uint64_t seed : {21, 22, 23}) {
    o.seed = seed;
    const SimulatedHumanDemo demo(task, o);
    SimHumanOptions exact_options = o;
    exact_options.detector.box_noise_fraction = 0.0;
    const SimulatedHumanDemo exact_demo(task, exact_options);
    const HumanDemoTruth& t = demo.truth();
    for (int i = 0; i < t.num_frames; ++i) {
      const bool sure_contact =
          i >= t.frame_interaction + o.detector.contact_lag_frames && i <= t.frame_end;
      const bool far = t.in_view[i] && !t.in_contact[i] &&
                       (t.p_BG[i] - HandlePosition_B(task, t.object_q[i])).norm() > 0.3;
      if (!sure_contact && !(far && i % 3 == 0)) continue;
      const HumanDemoFrame f = demo.Frame(i);
      const nlohmann::json hands = Parse(prior::DetectionsJsonLine(f.detections))["hands"];
      ASSERT_LE(hands.size(), 1u);
      if (far) {
        for (const auto& h : hands) {
          ++far_detected;
          far_contact_state += h["state"] == 3 || h["state"] == 4;
        }
        continue;
      }
      ++frames;
      if (hands.empty()) {
        ++missed;
        continue;
      }
      ++detected;
      const auto& h = hands[0];
      wrong_state += !(h["state"] == 3 || h["state"] == 4);
      wrong_side += h["side"] != "R";
      // The box's edges against the exact box (the same demonstration without box noise: the
      // same draws, so the same frames are detected): N(0, 5 % of the box's size) each.
      const auto exact = Parse(prior::DetectionsJsonLine(exact_demo.Frame(i).detections))["hands"];
      ASSERT_EQ(exact.size(), 1u) << i;
      const auto& e = exact[0]["bbox"];
      const double w = e[2].get<double>() - e[0].get<double>(),
                   ht = e[3].get<double>() - e[1].get<double>();
      for (int k = 0; k < 4; ++k)
        edge_errors.push_back((h["bbox"][k].get<double>() - e[k].get<double>()) /
                              (k % 2 == 0 ? w : ht));
    }
  }
  ASSERT_GT(frames, 100);
  EXPECT_NEAR(static_cast<double>(missed) / frames, 0.2, Binomial4Sigma(0.2, frames));
  EXPECT_NEAR(static_cast<double>(wrong_state) / detected, 0.25, Binomial4Sigma(0.25, detected));
  EXPECT_NEAR(static_cast<double>(wrong_side) / detected, 0.2, Binomial4Sigma(0.2, detected));
  // Away from the handle the hand is never taken for one in contact.
  EXPECT_GT(far_detected, 10);
  EXPECT_EQ(far_contact_state, 0);
  // The edges' sd: 4 standard deviations of an RMS of n draws (relative sd 1 / sqrt(2 n)); the
  // boxes are clipped to the image and rounded to 0.01 px, which changes nothing here.
  double sum2 = 0.0;
  for (double x : edge_errors) sum2 += x * x;
  const double rms = std::sqrt(sum2 / edge_errors.size());
  EXPECT_NEAR(rms, 0.05, 0.05 * 4.0 / std::sqrt(2.0 * edge_errors.size()));
}

TEST(SimHuman, LeftHandIsReportedL) {
  const Task task = WithSmallCamera(LoadTask("drawer_a"), 320);
  SimHumanOptions o;
  o.hand = "L";
  o.detector.side_error = 0.0;
  const SimulatedHumanDemo demo(task, o);
  const HumanDemoTruth& t = demo.truth();
  EXPECT_EQ(t.hand, "L");
  int left_in_contact = 0;
  for (int i = t.frame_interaction + 3; i <= t.frame_end; i += 5) {
    const nlohmann::json j = Parse(prior::DetectionsJsonLine(demo.Frame(i).detections));
    for (const auto& h : j["hands"]) {
      if (h["state"] == 3 || h["state"] == 4) {
        EXPECT_EQ(h["side"], "L") << i;
        left_in_contact += 1;
        EXPECT_TRUE(BoxContains(h["bbox"], GraspPixel(demo, i))) << i;
      }
    }
  }
  EXPECT_GT(left_in_contact, 3);
}

TEST(SimHuman, CalibrationErrorHasItsSigma) {
  const Task task = LoadTask("drawer_a");
  SimHumanOptions o;
  double sum_t2 = 0.0, sum_r2 = 0.0;
  constexpr int kSeeds = 60;
  for (int seed = 0; seed < kSeeds; ++seed) {
    o.seed = seed;
    const SimulatedHumanDemo demo(task, o);
    const HumanDemoTruth& t = demo.truth();
    sum_t2 += (t.X_BC_written.translation() - t.X_BC_true.translation()).squaredNorm();
    sum_r2 += RotationLog(t.X_BC_written.linear() * t.X_BC_true.linear().transpose())
                  .squaredNorm();
  }
  // 3 * 60 = 180 squared N(0, sigma) draws: the RMS is within 4 / sqrt(2 * 180) = 30 % of sigma
  // at 4 standard deviations (the RMS of n draws has a relative sd of 1 / sqrt(2 n)).
  EXPECT_NEAR(std::sqrt(sum_t2 / (3 * kSeeds)), o.calibration_error_m, 0.3 * o.calibration_error_m);
  EXPECT_NEAR(std::sqrt(sum_r2 / (3 * kSeeds)), o.calibration_error_rad,
              0.3 * o.calibration_error_rad);
  o.calibration_error_m = 0.0;
  o.calibration_error_rad = 0.0;
  const SimulatedHumanDemo exact(task, o);
  EXPECT_TRUE(exact.truth().X_BC_written.isApprox(exact.truth().X_BC_true, 1e-15));
}

TEST(SimHuman, WritesEveryFile) {
  const Task task = WithSmallCamera(LoadTask("drawer_a"), 160);
  SimHumanOptions o;
  o.duration_s = 14.0;
  o.fps = 10.0;
  const std::filesystem::path dir = whirl::testing::UniqueTempPath("sim_human_files");
  std::filesystem::remove_all(dir);
  int calls = 0, last_done = 0, total = 0;
  const HumanDemoTruth t = WriteSimHumanDemo(task, o, dir, [&](int done, int n) {
    ++calls;
    EXPECT_EQ(done, last_done + 1);
    last_done = done;
    total = n;
  });
  EXPECT_EQ(t.num_frames, 140);
  EXPECT_EQ(calls, 140);
  EXPECT_EQ(total, 140);
  const SimulatedHumanDemo demo(task, o);
  std::ifstream lines(dir / "detections.jsonl");
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    EXPECT_EQ(line, prior::DetectionsJsonLine(demo.Frame(n, false).detections)) << n;
    ++n;
  }
  EXPECT_EQ(n, 140);
  for (int i : {0, t.frame_interaction, 139}) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    const cv::Mat colour = cv::imread((dir / "frames" / name).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat depth = cv::imread((dir / "depth" / name).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat label = cv::imread((dir / "labels" / name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(colour.type(), CV_8UC3) << name;
    ASSERT_EQ(depth.type(), CV_16UC1) << name;
    ASSERT_EQ(label.type(), CV_16UC1) << name;
    const cv::Mat mask = cv::imread((dir / "masks" / name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(mask.type(), CV_8UC1) << name;
    EXPECT_EQ(depth.cols, 160);
    EXPECT_EQ(depth.rows, 120);
    const HumanDemoFrame f = demo.Frame(i);
    EXPECT_EQ(cv::countNonZero(depth != f.rgbd.depth_mm), 0) << name;
    EXPECT_EQ(cv::countNonZero(label != f.rgbd.label), 0) << name;
    EXPECT_EQ(cv::countNonZero(mask != f.person_mask), 0) << name;
    EXPECT_EQ(CountLabel(label, kLabelHand) > 0, i == t.frame_interaction) << name;
    EXPECT_GT(CountLabel(label, kLabelKitchen), 0);
    EXPECT_GT(CountLabel(label, kLabelFloor), 0);
  }
  const calibration::CameraModel camera = calibration::LoadCameraYaml(dir / "camera.yaml");
  EXPECT_EQ(camera.width_px, 160);
  EXPECT_NEAR(camera.fx_px, task.camera.fx_px, 1e-9);
  const calibration::StoredCalibration calibration =
      calibration::LoadCalibrationYaml(dir / "calibration.yaml");
  // calibration.yaml holds X_BC_written (to the digits it writes), not the truth.
  EXPECT_LT((calibration.X_BC.translation() - t.X_BC_written.translation()).norm(), 1e-9);
  EXPECT_LT(RotationAngleBetween(calibration.X_BC.linear(), t.X_BC_written.linear()),
            1e-9);
  EXPECT_GT((calibration.X_BC.translation() - t.X_BC_true.translation()).norm(), 1e-5);
  EXPECT_NEAR(calibration.stddev_translation_m.x(), o.calibration_error_m, 1e-15);
  std::ifstream truth_yaml(dir / "ground_truth.yaml");
  const std::string truth_text((std::istreambuf_iterator<char>(truth_yaml)),
                               std::istreambuf_iterator<char>());
  EXPECT_NE(truth_text.find("frame_interaction: " + std::to_string(t.frame_interaction)),
            std::string::npos);
  EXPECT_NE(truth_text.find("X_BC_written:"), std::string::npos);
  std::ifstream csv(dir / "ground_truth_track.csv");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 141);  // a header and one row per frame
  std::filesystem::remove_all(dir);
}

// The person's pixels in a label image: the body and both hands with their forearms.
cv::Mat PersonPixels(const cv::Mat& label) {
  return (label == kLabelPerson) | (label == kLabelHand) | (label == kLabelOtherHand);
}

// The person is drawn whole (body, head, legs, upper arms) while they are in the picture, and
// walks in from, and out to, where no part of them is in it: the first and last frames show the
// kitchen alone. Off, only the hands and forearms are drawn.
TEST(SimHuman, ThePersonIsInThePictureWithTheirHandsAndOnlyThen) {
  for (const char* name : {"drawer_a", "door_b", "dishwasher_c"}) {
    SCOPED_TRACE(name);
    const Task task = WithSmallCamera(LoadTask(name), 160);
    const SimulatedHumanDemo demo(task);
    const HumanDemoTruth& t = demo.truth();
    for (int i : {0, demo.num_frames() - 1}) {
      EXPECT_EQ(cv::countNonZero(PersonPixels(demo.Frame(i).rgbd.label)), 0) << i;
    }
    int body_frames = 0;
    for (int i = t.frame_interaction; i <= t.frame_end; i += 5) {
      body_frames += CountLabel(demo.Frame(i).rgbd.label, kLabelPerson) > 20;
    }
    // Every camera sees at least the upper arm of the person holding the handle.
    EXPECT_GT(body_frames, 0);
    SimHumanOptions hands_only;
    hands_only.body = false;
    const SimulatedHumanDemo bare(task, hands_only);
    EXPECT_EQ(CountLabel(bare.Frame(bare.truth().frame_interaction).rgbd.label, kLabelPerson), 0);
  }
}

// The body hides the hand at times (an upper arm or the torso between the camera and the fist:
// dishwasher_b's in 13 of 44 contact frames), but every shipped camera sees the hand holding the
// handle in most of the contact. Printed: the same count without the body (the same draws; for
// doors and drawers the person walks in from nearer, so the frames fall at other phases).
TEST(SimHuman, TheHandAtTheHandleIsSeenPastTheBody) {
  for (const Task& full : LoadTasks(TasksDir())) {
    SCOPED_TRACE(full.name);
    const Task task = WithSmallCamera(full, 320);
    SimHumanOptions bare_options;
    bare_options.body = false;
    const SimulatedHumanDemo demo(task), bare(task, bare_options);
    const HumanDemoTruth& t = demo.truth();
    int frames = 0, found_with = 0, found_without = 0;
    double shift_sum = 0.0;
    for (int i = t.frame_interaction; i <= t.frame_end; i += 2) {
      ++frames;
      const auto hands_with = Parse(prior::DetectionsJsonLine(demo.Frame(i, false).detections))["hands"];
      const auto hands_without = Parse(prior::DetectionsJsonLine(bare.Frame(i, false).detections))["hands"];
      found_with += !hands_with.empty();
      found_without += !hands_without.empty();
      if (!hands_with.empty() && !hands_without.empty()) {
        const auto& a = hands_with[0]["bbox"];
        const auto& b = hands_without[0]["bbox"];
        shift_sum += std::hypot(a[0].get<double>() + a[2].get<double>() - b[0].get<double>() - b[2].get<double>(),
                                a[1].get<double>() + a[3].get<double>() - b[1].get<double>() - b[3].get<double>()) / 2;
      }
    }
    std::cout << full.name << ": hand found in " << found_with << " of " << frames
              << " contact frames with the body, " << found_without << " without; mean box shift "
              << shift_sum / std::max(1, std::min(found_with, found_without)) << " px\n";
    EXPECT_GE(found_with, 0.6 * frames);
  }
}

// The simulated Mask R-CNN mask: close to the person's pixels but not equal (the box noise and
// the 28 x 28 mask head), empty where the person is not in the picture, missed at its rate.
TEST(SimHuman, PersonMaskFollowsThePersonWithMaskRcnnsCoarseness) {
  const Task task = WithSmallCamera(LoadTask("drawer_a"), 320);
  const SimulatedHumanDemo demo(task);
  std::vector<double> iou;
  int empty_with_person = 0, frames_with_person = 0;
  for (int i = 0; i < demo.num_frames(); i += 3) {
    const HumanDemoFrame f = demo.Frame(i);
    ASSERT_EQ(f.person_mask.type(), CV_8UC1);
    ASSERT_EQ(f.person_mask.size(), f.rgbd.label.size());
    const cv::Mat truth = PersonPixels(f.rgbd.label);
    const int n_truth = cv::countNonZero(truth);
    if (n_truth == 0) {
      EXPECT_EQ(cv::countNonZero(f.person_mask), 0) << i;
      continue;
    }
    if (n_truth < 500) continue;  // a sliver at the edge of the picture
    ++frames_with_person;
    if (cv::countNonZero(f.person_mask) == 0) {
      ++empty_with_person;
      continue;
    }
    iou.push_back(static_cast<double>(cv::countNonZero(truth & f.person_mask)) /
                  cv::countNonZero(truth | f.person_mask));
  }
  ASSERT_GT(frames_with_person, 30);
  // Missed at 2 %: within 4 binomial standard deviations.
  EXPECT_LE(static_cast<double>(empty_with_person) / frames_with_person,
            0.02 + Binomial4Sigma(0.02, frames_with_person));
  std::sort(iou.begin(), iou.end());
  const double median = iou[iou.size() / 2];
  std::cout << "person mask IoU: median " << median << ", 10th percentile " << iou[iou.size() / 10]
            << " over " << iou.size() << " frames; missed " << empty_with_person << "\n";
  // A coarse mask: most of the person, with a few pixels of boundary wrong; never exact.
  EXPECT_GT(median, 0.75);
  EXPECT_LT(median, 0.99);
  SimHumanOptions off;
  off.segmenter.enabled = false;
  EXPECT_TRUE(SimulatedHumanDemo(task, off).Frame(demo.truth().frame_interaction).person_mask.empty());
}

TEST(SimHuman, UnwritableFolderIsAnErrorNamingIt) {
  const Task task = WithSmallCamera(LoadTask("drawer_a"), 160);
  const std::filesystem::path file = whirl::testing::UniqueTempPath("sim_human_not_a_folder");
  std::ofstream(file) << "x";
  SimHumanOptions o;
  o.duration_s = 14.0;
  o.fps = 5.0;
  try {
    WriteSimHumanDemo(task, o, file / "demo");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace whirl::sim
