// The simulated human demonstrations (sim/human_demo.h) through the real prior extraction: the
// prior's waypoints, contact frames and roll against the demonstration's truth. Figures and the
// analysis of the errors: docs/simulated-kitchen.md, "Through the prior" and
// "What the tests bound".

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "test_tmp.h"
#include "whirl/common/statistics.h"
#include "whirl/prior/detections.h"
#include "whirl/prior/prior.h"
#include "whirl/prior/prior_file.h"
#include "whirl/sim/human_demo.h"
#include "whirl/sim/task.h"

namespace whirl::sim {
namespace {

using Eigen::Vector3d;

Task LoadDemoTask(const std::string& name) {
  return LoadTaskYaml(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/tasks" /
                            (name + ".yaml"));
}

// A demonstration as a study records it: every detections line, and the depth of the frames
// with a hand in view (the others are not rendered; the prior never reads them).
struct Recording {
  HumanDemoTruth truth;
  calibration::CameraModel camera;
  prior::Detections detections;
  std::map<int, cv::Mat> depth;
};

Recording Record(const Task& task, const SimHumanOptions& options) {
  const SimulatedHumanDemo demo(task, options);
  Recording r;
  r.truth = demo.truth();
  r.camera = demo.camera();
  std::ostringstream lines;
  for (int i = 0; i < demo.num_frames(); ++i) {
    HumanDemoFrame f = demo.Frame(i, /*render_out_of_view=*/false);
    lines << prior::DetectionsJsonLine(f.detections) << '\n';
    if (!f.rgbd.depth_mm.empty()) r.depth[i] = std::move(f.rgbd.depth_mm);
  }
  std::istringstream in(lines.str());
  r.detections = prior::ParseDetectionsJsonl(in, task.name + " demonstration");
  return r;
}

prior::HumanPrior Extract(const Recording& r, const prior::PriorOptions& options = {}) {
  const prior::DepthForFrame depth = [&r](int frame) {
    const auto it = r.depth.find(frame);
    if (it == r.depth.end()) throw std::invalid_argument("no depth frame " + std::to_string(frame));
    return it->second;
  };
  return prior::ExtractHumanPrior(r.detections, depth, r.camera, r.truth.X_BC_written, options);
}

// The gripper's closing direction in B at Ψ's yaw, pitch and roll (docs/notation.md,
// "The action Ψ"; docs/prior.md, "5. f_map: wrist orientation": at roll 0 the fingers close along
// c0, horizontal; the roll turns about the pointing direction p, taking c0 towards u0).
Vector3d ClosingAxis_B(double yaw, double pitch, double roll) {
  const Vector3d c0(std::cos(yaw), std::sin(yaw), 0.0);
  const Vector3d u0(-std::sin(yaw) * std::sin(pitch), std::cos(yaw) * std::sin(pitch),
                    std::cos(pitch));
  return std::cos(roll) * c0 + std::sin(roll) * u0;
}

// Recordings the tests below share (each takes some 8 s to render), by task, seed and whether
// the detector makes its categorical errors (misses, wrong states, their lag, wrong sides) or
// only the box and FrankMocap noise. Dishwashers are recorded without the D415's invalid depth
// band (40 px at 640); every shipped camera keeps the handle at least 60 px inside the image, so
// the band does not reach the hand at the handle either way (docs/simulated-kitchen.md,
// "What the tests bound", which also says why the band is off).
const Recording& Recorded(const std::string& name, std::uint64_t seed, bool categorical_errors) {
  static std::map<std::tuple<std::string, std::uint64_t, bool>, Recording> recordings;
  const auto key = std::make_tuple(name, seed, categorical_errors);
  auto it = recordings.find(key);
  if (it == recordings.end()) {
    const Task task = LoadDemoTask(name);
    SimHumanOptions options;
    options.seed = seed;
    if (task.type == TaskType::kDishwasher) options.camera.invalid_band_px_at_640 = 0;
    if (!categorical_errors) {
      options.detector.miss_probability = 0.0;
      options.detector.state_flicker = 0.0;
      options.detector.contact_lag_frames = 0;
      options.detector.side_error = 0.0;
    }
    it = recordings.emplace(key, Record(task, options)).first;
  }
  return it->second;
}

struct Errors {
  double interaction_m, mid_m, end_m;
  int frame_interaction, frame_end;
  double k_dot_c;  // |knuckle line . closing axis|
};

Errors Compare(const prior::HumanPrior& prior, const HumanDemoTruth& t, const std::string& what) {
  const Errors e{(prior.h_interaction_B - t.h_interaction_B).norm(),
                 (prior.h_mid_B - t.h_mid_B).norm(),
                 (prior.h_end_B - t.h_end_B).norm(),
                 prior.frame_interaction - t.frame_interaction,
                 prior.frame_end - t.frame_end,
                 std::abs(t.knuckle_axis_B.dot(
                     ClosingAxis_B(prior.yaw_rad, prior.pitch_rad, prior.roll_rad)))};
  std::printf(
      "%-26s w_interaction %5.1f mm, w_mid %5.1f mm, w_end %5.1f mm; frames %+d / %+d; "
      "|k.c| %.2f\n",
      what.c_str(), 1e3 * e.interaction_m, 1e3 * e.mid_m, 1e3 * e.end_m, e.frame_interaction,
      e.frame_end, e.k_dot_c);
  return e;
}

// Error bounds, from the analysis in docs/simulated-kitchen.md, "What the tests bound". They
// allow for the hand-depth heuristic at its back-of-hand value (2 cm); with the default (4.5 cm)
// the interaction error is below 3 cm (InteractionBiasIsTheHandDepthOffset):
// - at t_interaction the fist is whole in view, and two biases add up: the camera sees the
//   fist's side, 4-6 cm in front of the bar along the ray where a view of the back of the hand
//   would put it 2 cm (hand_depth_offset_m), and the box centre is the fist's centre, 2.5 cm from
//   the bar towards the wrist: sqrt(4^2 + 2.5^2) = 4.7 cm, and 0.8 cm for the box and depth noise;
// - during and after the pull, an opened door or dishwasher door hides most of the fist from
//   the task's camera (it sees the door's inner face); the box is then the visible part at the
//   door's edge, up to a fist's length (10 cm) from the bar.
constexpr double kInteractionBoundM = 0.055;
constexpr double kPullBoundM = 0.10;
// The roll: FrankMocap's per-demonstration bias tilts the knuckle line by the bias's component
// across it, Rayleigh with sigma = wrist_noise_rad = 0.2 rad (the per-frame noise averages out
// over the segment); 4 sigma = 0.8 rad, so |k . c| <= sin(0.8) = 0.72 (a gripper at roll 0
// closes along a horizontal bar: |k . c| = 1).
constexpr double kRollBound = 0.72;
// With the detector's mistakes a contact segment moves by at most the lag (3 frames), plus a
// joined pair of wrong states: merge_gap_frames (6) and half the Savitzky-Golay window (4).
constexpr int kSegmentShiftFrames = 13;
// A segment that moved takes its waypoints up to that many frames early or late, on the final
// approach or the pull: up to 0.15 m/s for 13 frames, 6.5 cm more.
constexpr double kShiftedInteractionBoundM = kInteractionBoundM + 0.065;

const char* const kDemoTasks[] = {"drawer_a", "door_a", "dishwasher_a"};

// A dishwasher door tips towards the camera as it opens and hides the fist on its outer side
// before the release: the contact segment ends that early (17-37 frames measured on the shipped
// dishwasher cameras). Real videos do the same; the end waypoint is then on the door's path but
// short of the release (docs/simulated-kitchen.md, the prior study).
int OccludedEndFrames(const std::string& name) { return name.rfind("dishwasher", 0) == 0 ? 40 : 0; }

// With only the box and FrankMocap noise, what remains is the geometry: the prior's heuristics
// against the hand's shape and what the camera sees of it.
TEST(SimHumanPrior, WithoutDetectorMistakesTheGeometryBoundsTheWaypoints) {
  for (const char* name : kDemoTasks) {
    SCOPED_TRACE(name);
    const Recording& r = Recorded(name, 1, false);
    const prior::HumanPrior prior = Extract(r);
    const Errors e = Compare(prior, r.truth, std::string(name) + " seed 1, no mistakes:");
    EXPECT_LT(e.interaction_m, kInteractionBoundM);
    EXPECT_LT(e.mid_m, kPullBoundM);
    EXPECT_LT(e.end_m, kPullBoundM);
    // No lag and no wrong state: the segment is the true contact, up to a frame at each end
    // where the fist is hidden or the box noise leaves the depth region.
    EXPECT_LE(std::abs(e.frame_interaction), 1);
    EXPECT_LE(e.frame_end, 1);
    EXPECT_GE(e.frame_end, -1 - OccludedEndFrames(name));
    EXPECT_LT(e.k_dot_c, kRollBound);
    EXPECT_TRUE(prior.grasp);
    EXPECT_TRUE(prior.roll_from_wrist);
    EXPECT_EQ(prior::HandSideName(prior.hand), r.truth.hand);
  }
}

// With every default error of the detector. A few demonstrations go wrong in ways the prior does
// not guard against (docs/simulated-kitchen.md, "What the tests bound"): independent wrong states
// near the handle (15 %) join the segment when two fall within merge_gap_frames of it, and the idle
// hand reported with the demonstrating hand's side, scored higher, takes its place in a frame (an
// outlier of half a metre when missed frames surround it). So the medians are bounded, and each
// prior only loosely.
TEST(SimHumanPrior, WithTheDetectorsMistakesTheMediansStayBounded) {
  std::vector<double> interaction, mid, end, frames;
  for (const char* name : kDemoTasks) {
    for (std::uint64_t seed : {1, 2}) {
      SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed));
      const Recording& r = Recorded(name, seed, true);
      const prior::HumanPrior prior = Extract(r);
      const Errors e =
          Compare(prior, r.truth, std::string(name) + " seed " + std::to_string(seed) + ":");
      interaction.push_back(e.interaction_m);
      mid.push_back(e.mid_m);
      end.push_back(e.end_m);
      frames.push_back(std::abs(e.frame_interaction));
      frames.push_back(std::abs(e.frame_end));
      EXPECT_LE(std::abs(e.frame_interaction), kSegmentShiftFrames);
      EXPECT_LE(e.frame_end, kSegmentShiftFrames);
      EXPECT_GE(e.frame_end, -kSegmentShiftFrames - OccludedEndFrames(name));
      EXPECT_LT(e.interaction_m, kShiftedInteractionBoundM);
      EXPECT_LT(e.k_dot_c, kRollBound);
      EXPECT_TRUE(prior.grasp);
    }
  }
  EXPECT_LT(Median(interaction), kInteractionBoundM);
  EXPECT_LT(Median(mid), kPullBoundM);
  EXPECT_LT(Median(end), kPullBoundM);
  // The lag: U{0..3} frames at each end, median 1.5; the Savitzky-Golay filter and the missed
  // frames at the edges move it by a frame or two.
  EXPECT_LE(Median(frames), 4.0);
}

// The bias at t_interaction is the prior's hand-depth heuristic. Its first default, 2 cm (half a
// hand's thickness, for a hand seen from its back), left the points 3-4.5 cm too near the camera:
// the camera beside the person sees the fist's side. With the default now half a fist's breadth
// (8.5 cm / 2 = 4.3 cm, rounded to 4.5 for the obliquity) the interaction waypoint of the same
// recordings comes within the 3 cm, and nearer than with 2 cm by 2.3 cm (drawer_a), 2.1
// (door_a) and 1.0 (dishwasher_a; 1.3 cm with the person's body left out, one recording each):
// at least 5 mm asked. What remains is mostly the box centre's 2.5 cm.
TEST(SimHumanPrior, InteractionBiasIsTheHandDepthOffset) {
  for (const char* name : kDemoTasks) {
    SCOPED_TRACE(name);
    const Recording& r = Recorded(name, 1, false);
    prior::PriorOptions back_of_hand;
    back_of_hand.hand_depth_offset_m = 0.02;
    const double e_default = (Extract(r).h_interaction_B - r.truth.h_interaction_B).norm();
    const double e_back = (Extract(r, back_of_hand).h_interaction_B - r.truth.h_interaction_B).norm();
    std::printf("%-12s w_interaction: %.1f mm with hand_depth_offset_m 0.02, %.1f mm with the default %.3f\n",
                name, 1e3 * e_back, 1e3 * e_default, prior::PriorOptions{}.hand_depth_offset_m);
    EXPECT_LT(e_default, 0.03);
    EXPECT_LT(e_default, e_back - 0.005);
  }
}

// The files WriteSimHumanDemo writes give the prior the in-memory recording gives (a 320 px
// camera and a 14 s video keep this short).
TEST(SimHumanPrior, FilesGiveThePriorOfTheRecording) {
  Task task = LoadDemoTask("drawer_a");
  calibration::CameraModel& cam = task.camera;
  cam.width_px = 320;
  cam.height_px = 240;
  cam.fx_px *= 0.5;
  cam.fy_px *= 0.5;
  cam.cx_px = (cam.cx_px + 0.5) * 0.5 - 0.5;
  cam.cy_px = (cam.cy_px + 0.5) * 0.5 - 0.5;
  SimHumanOptions options;
  options.duration_s = 14.0;
  const std::filesystem::path dir = whirl::testing::UniqueTempPath("sim_human_prior");
  std::filesystem::remove_all(dir);
  const HumanDemoTruth truth = WriteSimHumanDemo(task, options, dir);
  const prior::HumanPrior from_files = prior::ExtractHumanPriorFromFiles(
      dir / "detections.jsonl", dir / "depth", dir / "camera.yaml", dir / "calibration.yaml");
  const prior::HumanPrior in_memory = Extract(Record(task, options));
  for (int k = 0; k < twin::kPsiSize; ++k) {
    // calibration.yaml holds X_BC to the digits it writes: nanometres here.
    EXPECT_NEAR(from_files.psi.v[k], in_memory.psi.v[k], 1e-6) << k;
  }
  EXPECT_EQ(from_files.frame_interaction, in_memory.frame_interaction);
  EXPECT_EQ(from_files.frame_end, in_memory.frame_end);
  // With the detector's mistakes, as in WithTheDetectorsMistakesTheMediansStayBounded.
  EXPECT_LT((from_files.h_interaction_B - truth.h_interaction_B).norm(), kShiftedInteractionBoundM);
  EXPECT_LE(std::abs(from_files.frame_interaction - truth.frame_interaction), kSegmentShiftFrames);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace whirl::sim
