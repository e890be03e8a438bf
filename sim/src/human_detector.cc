// The simulated 100DOH hand-object detector with FrankMocap's wrist rotation, and the simulated
// Mask R-CNN person segmentation (SimulatedHumanDemo::Plan::Detect, SegmentPerson).
// The method and the source of every number: docs/simulated-kitchen.md.

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "human_demo_internal.h"
#include "whirl/common/pose.h"
#include "whirl/sim/kitchen_view.h"

namespace whirl::sim {

using namespace internal;

namespace {

// x rounded to `digits` decimals (the nearest double to the decimal: it prints short).
double Round(double x, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(x * scale) / scale;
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

}  // namespace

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

}  // namespace whirl::sim
