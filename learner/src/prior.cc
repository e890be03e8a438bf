#include "whirl/common/yaml_file.h"
#include "whirl/learner/prior.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "whirl/calibration/camera_to_base.h"
#include "whirl/common/file_io.h"

namespace whirl::learner {
namespace {

using calibration::CameraModel;
using Eigen::Vector3d;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const Vector3d kNaN3(kNaN, kNaN, kNaN);

struct SurfaceFit {
  Vector3d normal_B;  // unit, towards the camera
  int inliers = 0;
};

// The plane of the surface around `centre_B` in one depth frame (PriorOptions::
// orientation_from_surface): the pixels (every second row and column) whose points lie within
// surface_radius_m of the centre, outside the hand's box grown by surface_box_grow; a RANSAC
// plane (a fixed seed: the same frame gives the same plane) with surface_inlier_m, refitted by
// least squares to its inliers. Only planes whose normal lies within surface_max_from_approach_rad
// of the approach direction are candidates. nullopt when fewer than 3 points or no candidate.
std::optional<SurfaceFit> FitSurfaceAround(const cv::Mat& depth, const CameraModel& camera,
                                           const Pose& X_BC, const Vector3d& centre_B,
                                           const std::array<double, 4>& bbox_px,
                                           const Vector3d& approach_B,
                                           const PriorOptions& options) {
  const double min_facing = std::cos(options.surface_max_from_approach_rad);
  const double cx = 0.5 * (bbox_px[0] + bbox_px[2]), cy = 0.5 * (bbox_px[1] + bbox_px[3]);
  const double hw = 0.5 * options.surface_box_grow * (bbox_px[2] - bbox_px[0]);
  const double hh = 0.5 * options.surface_box_grow * (bbox_px[3] - bbox_px[1]);
  std::vector<Vector3d> points;
  const double r2 = options.surface_radius_m * options.surface_radius_m;
  for (int v = 0; v < depth.rows; v += 2) {
    const auto* row = depth.ptr<std::uint16_t>(v);
    for (int u = 0; u < depth.cols; u += 2) {
      if (std::abs(u - cx) <= hw && std::abs(v - cy) <= hh) continue;
      const double z = row[u] * options.depth_scale_m_per_unit;
      if (row[u] == 0 || z < options.min_depth_m || z > options.max_depth_m) continue;
      const auto p_C = camera.Deproject(Eigen::Vector2d(u, v), z);
      if (!p_C) continue;
      const Vector3d p_B = X_BC * *p_C;
      if ((p_B - centre_B).squaredNorm() <= r2) points.push_back(p_B);
    }
  }
  const int n = static_cast<int>(points.size());
  if (n < 3) return std::nullopt;
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> pick(0, n - 1);
  Vector3d best_normal = Vector3d::Zero();
  Vector3d best_point = Vector3d::Zero();
  int best_count = -1;
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d& a = points[pick(rng)];
    const Vector3d& b = points[pick(rng)];
    const Vector3d& c = points[pick(rng)];
    const Vector3d normal = (b - a).cross(c - a);
    if (normal.norm() < 1e-9) continue;
    const Vector3d unit = normal.normalized();
    // Only a surface the hand came towards: a side panel beside the handle is not its front.
    if (std::abs(unit.dot(approach_B)) < min_facing) continue;
    int count = 0;
    for (const Vector3d& p : points) count += std::abs(unit.dot(p - a)) <= options.surface_inlier_m;
    if (count > best_count) {
      best_count = count;
      best_normal = unit;
      best_point = a;
    }
  }
  if (best_count < 3) return std::nullopt;
  Vector3d mean = Vector3d::Zero();
  std::vector<Vector3d> inliers;
  for (const Vector3d& p : points) {
    if (std::abs(best_normal.dot(p - best_point)) <= options.surface_inlier_m) inliers.push_back(p);
  }
  for (const Vector3d& p : inliers) mean += p;
  mean /= static_cast<double>(inliers.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Vector3d& p : inliers) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Vector3d normal = eig.eigenvectors().col(0);  // the smallest eigenvalue's
  const Vector3d camera_B = X_BC.translation();
  if (normal.dot(camera_B - mean) < 0) normal = -normal;
  return SurfaceFit{normal.normalized(), static_cast<int>(inliers.size())};
}

std::string SourceName(const Detections& d) {
  return d.source.empty() ? std::string("detections") : d.source.string();
}

// The highest-scored hand of `side` at or above the score threshold, or null.
const HandDetection* BestHand(const DetectionFrame& f, HandSide side, double min_score) {
  const HandDetection* best = nullptr;
  for (const HandDetection& h : f.hands) {
    if (h.side != side || h.score < min_score) continue;
    if (best == nullptr || h.score > best->score) best = &h;
  }
  return best;
}

// The hand of `side` that continues the track: with a hand chosen `frames_since` frames ago
// (within track_continuity_frames), the candidate whose box centre is nearest to that hand's,
// or none when even the nearest jumped farther than a hand moves (another hand reported with
// this side while the tracked one is missed); otherwise the highest scored.
const HandDetection* ContinuingHand(const DetectionFrame& f, HandSide side, const PriorOptions& options,
                                    const HandDetection* last, int frames_since) {
  if (last == nullptr || frames_since > options.track_continuity_frames) {
    return BestHand(f, side, options.min_hand_score);
  }
  auto size = [](const HandDetection& h) {
    return std::max(h.bbox_px[2] - h.bbox_px[0], h.bbox_px[3] - h.bbox_px[1]);
  };
  const Eigen::Vector2d c_last = last->CentrePx();
  const HandDetection* nearest = nullptr;
  double d_nearest = std::numeric_limits<double>::infinity();
  for (const HandDetection& h : f.hands) {
    if (h.side != side || h.score < options.min_hand_score) continue;
    const double d = (h.CentrePx() - c_last).norm();
    if (d < d_nearest) nearest = &h, d_nearest = d;
  }
  if (nearest == nullptr) return nullptr;
  const double box_px = std::max(size(*last), size(*nearest));
  const double allowed_px =
      box_px * std::max(options.min_jump_box_sizes, options.max_jump_box_sizes_per_frame * frames_since);
  return d_nearest <= allowed_px ? nearest : nullptr;
}

// Inclusive index ranges.
struct Run {
  int begin = 0;
  int end = 0;
  int length() const { return end - begin + 1; }
};

// Runs where the smoothed contact exceeds the threshold, with runs separated by at most
// `merge_gap` frames joined.
std::vector<Run> ContactRuns(const std::vector<double>& smoothed, double threshold, int merge_gap) {
  std::vector<Run> runs;
  const int n = static_cast<int>(smoothed.size());
  for (int i = 0; i < n;) {
    if (!(smoothed[i] > threshold)) {
      ++i;
      continue;
    }
    int j = i;
    while (j + 1 < n && smoothed[j + 1] > threshold) ++j;
    if (!runs.empty() && i - runs.back().end - 1 <= merge_gap) {
      runs.back().end = j;
    } else {
      runs.push_back({i, j});
    }
    i = j + 1;
  }
  return runs;
}

// Per-coordinate median over a centred window, at the samples that are finite (a missing sample
// stays missing; FillGaps decides about it). Neighbours enter in symmetric pairs (i - j, i + j),
// both finite, so that next to a gap or an end the window shrinks instead of leaning to one side:
// a one-sided window would lag a moving hand by a frame or more.
std::vector<Vector3d> TemporalMedian(const std::vector<Vector3d>& p, int window) {
  const int n = static_cast<int>(p.size());
  const int half = window / 2;
  std::vector<Vector3d> out(n, kNaN3);
  std::vector<double> values;
  for (int i = 0; i < n; ++i) {
    if (!p[i].allFinite()) continue;
    for (int k = 0; k < 3; ++k) {
      values.assign(1, p[i][k]);
      for (int j = 1; j <= half && i - j >= 0 && i + j < n; ++j) {
        if (p[i - j].allFinite() && p[i + j].allFinite()) {
          values.push_back(p[i - j][k]);
          values.push_back(p[i + j][k]);
        }
      }
      const size_t m = values.size() / 2;
      std::nth_element(values.begin(), values.begin() + m, values.end());
      double median = values[m];
      if (values.size() % 2 == 0) {
        median = 0.5 * (median + *std::max_element(values.begin(), values.begin() + m));
      }
      out[i][k] = median;
    }
  }
  return out;
}

// Linear interpolation across interior runs of at most `max_gap` missing samples.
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

double WrapAngle(double angle, double min) {
  const double two_pi = 2.0 * M_PI;
  return angle - two_pi * std::floor((angle - min) / two_pi);
}

// The gripper's pointing direction, and its closing (c0) and up (u0) directions at roll 0, for
// a yaw and pitch (design.md: neutral along −y of B, fingers horizontal; on the Stretch the yaw
// turns about +z and positive pitch raises the fingertips).
struct GripperAxes {
  Vector3d pointing, closing, up;
};
GripperAxes AxesAt(double yaw, double pitch) {
  const double sy = std::sin(yaw), cy = std::cos(yaw), sp = std::sin(pitch), cp = std::cos(pitch);
  return {Vector3d(sy * cp, -cy * cp, sp), Vector3d(cy, sy, 0.0), Vector3d(-sy * sp, cy * sp, cp)};
}

// The point half way along the arc length of the track's positions p_BH at `valid` (indices
// into `track`, in order, all finite) from valid[0] to valid[last], and when the hand was there:
// both interpolated between the two samples around it. valid[0]'s when the arc has no length.
struct ArcPoint {
  Vector3d p_B;
  double t_s = 0.0;
};
// The arc length of the track's positions at `valid` from valid[0] to valid[last] (m).
double ArcLength(const std::vector<PriorTrackSample>& track, const std::vector<int>& valid, int last) {
  double length = 0.0;
  for (int k = 1; k <= last; ++k) length += (track[valid[k]].p_BH - track[valid[k - 1]].p_BH).norm();
  return length;
}
ArcPoint HalfWayAlong(const std::vector<PriorTrackSample>& track, const std::vector<int>& valid,
                      int last) {
  std::vector<double> arc(last + 1, 0.0);
  for (int k = 1; k <= last; ++k) {
    arc[k] = arc[k - 1] + (track[valid[k]].p_BH - track[valid[k - 1]].p_BH).norm();
  }
  ArcPoint out{track[valid[0]].p_BH, track[valid[0]].t_s};
  const double half = 0.5 * arc[last];
  for (int k = 1; k <= last && half > 0.0; ++k) {
    if (arc[k] < half) continue;
    const double a = (half - arc[k - 1]) / std::max(arc[k] - arc[k - 1], 1e-12);
    out.p_B = (1.0 - a) * track[valid[k - 1]].p_BH + a * track[valid[k]].p_BH;
    out.t_s = (1.0 - a) * track[valid[k - 1]].t_s + a * track[valid[k]].t_s;
    break;
  }
  return out;
}

}  // namespace

bool PriorOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(min_hand_score >= 0.0 && min_hand_score <= 1.0))
    return fail("min_hand_score must be in [0, 1]");
  if (max_gap_frames < 0) return fail("max_gap_frames must be >= 0");
  if (track_continuity_frames < 0) return fail("track_continuity_frames must be >= 0");
  if (!(max_jump_box_sizes_per_frame > 0.0)) return fail("max_jump_box_sizes_per_frame must be > 0");
  if (!(min_jump_box_sizes > 0.0)) return fail("min_jump_box_sizes must be > 0");
  if (sg_window_frames < 1 || sg_window_frames % 2 == 0) {
    return fail("sg_window_frames must be odd and positive");
  }
  if (sg_order < 0 || sg_order >= sg_window_frames) {
    return fail("sg_order must be in [0, sg_window_frames - 1]");
  }
  if (!(contact_threshold > 0.0 && contact_threshold < 1.0)) {
    return fail("contact_threshold must be in (0, 1)");
  }
  if (merge_gap_frames < 0) return fail("merge_gap_frames must be >= 0");
  if (min_contact_frames < 1) return fail("min_contact_frames must be >= 1");
  if (!(depth_scale_m_per_unit > 0.0)) return fail("depth_scale_m_per_unit must be positive");
  if (!(min_depth_m >= 0.0 && max_depth_m > min_depth_m)) {
    return fail("min_depth_m and max_depth_m must satisfy 0 <= min_depth_m < max_depth_m");
  }
  if (!(depth_box_fraction > 0.0 && depth_box_fraction <= 1.0)) {
    return fail("depth_box_fraction must be in (0, 1]");
  }
  if (!(depth_percentile >= 0.0 && depth_percentile < 1.0)) {
    return fail("depth_percentile must be in [0, 1)");
  }
  if (!(depth_cluster_m > 0.0)) return fail("depth_cluster_m must be positive");
  if (min_depth_pixels < 1) return fail("min_depth_pixels must be >= 1");
  if (!std::isfinite(hand_depth_offset_m)) return fail("hand_depth_offset_m must be finite");
  if (position_median_frames < 1 || position_median_frames % 2 == 0) {
    return fail("position_median_frames must be odd and positive");
  }
  if (!(approach_distance_m > 0.0)) return fail("approach_distance_m must be positive");
  if (approach_max_frames < 1) return fail("approach_max_frames must be >= 1");
  if (!(min_approach_m > 0.0 && min_approach_m <= approach_distance_m)) {
    return fail("min_approach_m must be in (0, approach_distance_m]");
  }
  if (!std::isfinite(yaw_min_rad)) return fail("yaw_min_rad must be finite");
  if (!(surface_radius_m > 0.0)) return fail("surface_radius_m must be positive");
  if (!(surface_box_grow >= 1.0)) return fail("surface_box_grow must be >= 1");
  if (!(surface_inlier_m > 0.0)) return fail("surface_inlier_m must be positive");
  if (surface_min_inliers < 3) return fail("surface_min_inliers must be >= 3");
  if (!(surface_max_from_approach_rad > 0.0 && surface_max_from_approach_rad <= M_PI / 2)) {
    return fail("surface_max_from_approach_rad must be in (0, pi/2]");
  }
  if (!(surface_max_tilt_rad > 0.0 && surface_max_tilt_rad <= M_PI / 2)) {
    return fail("surface_max_tilt_rad must be in (0, pi/2]");
  }
  if (!(grasp_fraction >= 0.0 && grasp_fraction <= 1.0))
    return fail("grasp_fraction must be in [0, 1]");
  return true;
}

std::optional<double> HandSurfaceDepthM(const cv::Mat& depth, const std::array<double, 4>& bbox_px,
                                        const PriorOptions& options) {
  if (depth.type() != CV_16UC1) {
    throw std::invalid_argument("hand depth: the depth frame is not CV_16UC1");
  }
  const double cx = 0.5 * (bbox_px[0] + bbox_px[2]), cy = 0.5 * (bbox_px[1] + bbox_px[3]);
  const double hw = 0.5 * options.depth_box_fraction * (bbox_px[2] - bbox_px[0]);
  const double hh = 0.5 * options.depth_box_fraction * (bbox_px[3] - bbox_px[1]);
  // Pixel centres inside the central box; a box narrower than a pixel keeps its centre pixel.
  auto range = [](double c, double h, int size, int* lo, int* hi) {
    *lo = static_cast<int>(std::ceil(c - h));
    *hi = static_cast<int>(std::floor(c + h));
    if (*lo > *hi) *lo = *hi = static_cast<int>(std::lround(c));
    *lo = std::max(*lo, 0);
    *hi = std::min(*hi, size - 1);
  };
  int u_lo, u_hi, v_lo, v_hi;
  range(cx, hw, depth.cols, &u_lo, &u_hi);
  range(cy, hh, depth.rows, &v_lo, &v_hi);
  std::vector<double> z;
  for (int v = v_lo; v <= v_hi; ++v) {
    const auto* row = depth.ptr<std::uint16_t>(v);
    for (int u = u_lo; u <= u_hi; ++u) {
      const double d = row[u] * options.depth_scale_m_per_unit;
      if (row[u] != 0 && d >= options.min_depth_m && d <= options.max_depth_m) z.push_back(d);
    }
  }
  if (static_cast<int>(z.size()) < options.min_depth_pixels) return std::nullopt;
  std::sort(z.begin(), z.end());
  const size_t first = static_cast<size_t>(std::floor(options.depth_percentile * (z.size() - 1)));
  const double z_near = z[first];
  size_t last = first;
  while (last + 1 < z.size() && z[last + 1] <= z_near + options.depth_cluster_m) ++last;
  const size_t count = last - first + 1;
  const size_t mid = first + count / 2;
  return count % 2 == 1 ? z[mid] : 0.5 * (z[mid - 1] + z[mid]);
}

HumanPrior ExtractHumanPrior(const Detections& detections, const DepthForFrame& depth_for_frame,
                             const CameraModel& camera, const Pose& X_BC,
                             const PriorOptions& options) {
  const std::string source = SourceName(detections);
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("prior options: " + why);
  if (!camera.IsValid(&why)) throw std::invalid_argument("prior: camera: " + why);
  if (!X_BC.matrix().allFinite()) throw std::invalid_argument("prior: X_BC is not finite");
  if (!depth_for_frame) throw std::invalid_argument("prior: no depth source given");
  if (detections.frames.empty()) throw std::invalid_argument(source + ": holds no frames");
  for (size_t i = 1; i < detections.frames.size(); ++i) {
    if (detections.frames[i].frame <= detections.frames[i - 1].frame ||
        detections.frames[i].t_s < detections.frames[i - 1].t_s) {
      throw std::invalid_argument(source + ": frames out of order at frame " +
                                  std::to_string(detections.frames[i].frame));
    }
  }

  // --- The frame grid: every frame index from the first to the last line. ---
  const int first_frame = detections.frames.front().frame;
  const int n = detections.frames.back().frame - first_frame + 1;
  constexpr int kMaxFrames = 10'000'000;  // 3.8 days at 30 fps: a larger span is a broken index
  if (n > kMaxFrames) {
    throw std::invalid_argument(source + ": frame indices span " + std::to_string(n) +
                                " frames; more than " + std::to_string(kMaxFrames));
  }
  std::vector<const DetectionFrame*> line_of(n, nullptr);
  for (const DetectionFrame& f : detections.frames) line_of[f.frame - first_frame] = &f;
  auto where = [&](int i) {
    const DetectionFrame* f = line_of[i];
    std::string s = "frame " + std::to_string(first_frame + i);
    if (f != nullptr && f->line > 0) s += " (" + source + ":" + std::to_string(f->line) + ")";
    return s;
  };

  // --- Which hand. ---
  struct SideStats {
    int detected = 0;
    int contact = 0;
  };
  std::map<HandSide, SideStats> stats;
  for (const DetectionFrame& f : detections.frames) {
    for (HandSide side : {HandSide::kLeft, HandSide::kRight}) {
      if (const HandDetection* h = BestHand(f, side, options.min_hand_score)) {
        ++stats[side].detected;
        if (IsObjectContact(h->state)) ++stats[side].contact;
      }
    }
  }
  const std::string frames_text = std::to_string(detections.frames.size()) + " frames";
  const std::string score_text = "score >= " + std::to_string(options.min_hand_score);
  HandSide side = HandSide::kRight;
  if (options.hand == HandChoice::kAuto) {
    const SideStats& l = stats[HandSide::kLeft];
    const SideStats& r = stats[HandSide::kRight];
    if (l.detected == 0 && r.detected == 0) {
      throw std::invalid_argument(source + ": no hand detected (" + score_text +
                                  ") in any of its " + frames_text);
    }
    if (l.contact == 0 && r.contact == 0) {
      throw std::invalid_argument(
          source +
          ": no contact ever: no hand is in contact with an object (state 3 or 4) in any "
          "of its " +
          frames_text + " (left hand detected in " + std::to_string(l.detected) + ", right in " +
          std::to_string(r.detected) + ")");
    }
    const bool left = l.contact > r.contact || (l.contact == r.contact && l.detected > r.detected);
    side = left ? HandSide::kLeft : HandSide::kRight;
  } else {
    side = options.hand == HandChoice::kLeft ? HandSide::kLeft : HandSide::kRight;
    const std::string name = side == HandSide::kLeft ? "left" : "right";
    if (stats[side].detected == 0) {
      throw std::invalid_argument(source + ": the " + name + " hand asked for is never detected (" +
                                  score_text + ") in its " + frames_text);
    }
    if (stats[side].contact == 0) {
      throw std::invalid_argument(source + ": no contact ever: the " + name +
                                  " hand is never in contact with an object (state 3 or 4)");
    }
  }
  const char* side_name = HandSideName(side);

  // --- The track: detection, contact c_t, bridged gaps, Savitzky-Golay. ---
  HumanPrior prior;
  prior.hand = side;
  prior.track.resize(n);
  std::vector<const HandDetection*> hand_of(n, nullptr);
  const HandDetection* last_hand = nullptr;
  int last_index = -1;
  for (int i = 0; i < n; ++i) {
    PriorTrackSample& s = prior.track[i];
    s.frame = first_frame + i;
    if (line_of[i] != nullptr) {
      s.t_s = line_of[i]->t_s;
      hand_of[i] = ContinuingHand(*line_of[i], side, options, last_hand, i - last_index);
      if (hand_of[i] != nullptr) {
        last_hand = hand_of[i];
        last_index = i;
      }
    }
    if (const HandDetection* h = hand_of[i]) {
      s.detected = true;
      s.state = static_cast<int>(h->state);
      s.centre_px = h->CentrePx();
      s.contact = IsObjectContact(h->state) ? 1.0 : 0.0;
    }
  }
  // Times of frames the file skips: linear between the lines around them.
  {
    std::vector<double> t(n, 0.0);
    for (int i = 0; i < n; ++i) t[i] = prior.track[i].t_s;
    FillGaps(t, n, [&](int i) { return line_of[i] == nullptr; });
    for (int i = 0; i < n; ++i) prior.track[i].t_s = t[i];
  }
  {
    std::vector<double> c(n);
    for (int i = 0; i < n; ++i) c[i] = prior.track[i].contact;
    FillGaps(c, options.max_gap_frames, [&](int i) { return hand_of[i] == nullptr; });
    const std::vector<double> smoothed =
        SavitzkyGolaySmooth(c, options.sg_window_frames, options.sg_order);
    for (int i = 0; i < n; ++i) {
      prior.track[i].contact = c[i];
      prior.track[i].contact_smoothed = smoothed[i];
    }
  }

  // --- The contact segment. ---
  std::vector<double> smoothed(n);
  for (int i = 0; i < n; ++i) smoothed[i] = prior.track[i].contact_smoothed;
  std::vector<Run> runs =
      ContactRuns(smoothed, options.contact_threshold, options.merge_gap_frames);
  std::erase_if(runs, [&](const Run& r) { return r.length() < options.min_contact_frames; });
  if (runs.empty()) {
    throw std::invalid_argument(
        source + ": no contact segment: the " + side_name +
        " hand's smoothed contact never exceeds " + std::to_string(options.contact_threshold) +
        " for " + std::to_string(options.min_contact_frames) + " frames (it is in contact in " +
        std::to_string(stats[side].contact) +
        " scattered frames: detector flicker, not an "
        "interaction)");
  }
  const Run segment = *std::max_element(runs.begin(), runs.end(), [](const Run& a, const Run& b) {
    return a.length() < b.length();  // max_element keeps the first of equals: the earliest
  });

  // --- 3-D positions in B. ---
  const Eigen::Matrix3d R_BC = X_BC.linear();
  std::vector<Vector3d> measured(n, kNaN3);
  cv::Mat depth_at_interaction;  // for the surface's normal (f_map, orientation)
  for (int i = 0; i < n; ++i) {
    const HandDetection* h = hand_of[i];
    if (h == nullptr) continue;
    const cv::Mat depth = depth_for_frame(first_frame + i);
    if (i == segment.begin) depth_at_interaction = depth;
    if (depth.type() != CV_16UC1 || depth.cols != camera.width_px ||
        depth.rows != camera.height_px) {
      throw std::invalid_argument(
          source + ": depth frame for " + where(i) + ": expected a CV_16UC1 image of " +
          std::to_string(camera.width_px) + "x" + std::to_string(camera.height_px) +
          " (the colour camera's size), got type " + std::to_string(depth.type()) + " of " +
          std::to_string(depth.cols) + "x" + std::to_string(depth.rows));
    }
    const std::optional<double> z = HandSurfaceDepthM(depth, h->bbox_px, options);
    if (!z) continue;
    const auto p_C = camera.Deproject(h->CentrePx(), *z + options.hand_depth_offset_m);
    if (p_C) measured[i] = X_BC * *p_C;
  }
  std::vector<Vector3d> p_B = TemporalMedian(measured, options.position_median_frames);
  FillGaps(p_B, options.max_gap_frames, [&](int i) { return !p_B[i].allFinite(); });
  for (int i = 0; i < n; ++i) {
    prior.track[i].p_BH_measured = measured[i];
    prior.track[i].p_BH = p_B[i];
  }
  const int i0 = segment.begin, i1 = segment.end;
  for (const auto& [i, what] : {std::pair{i0, "t_interaction"}, std::pair{i1, "t_end"}}) {
    if (!p_B[i].allFinite()) {
      throw std::invalid_argument(
          source + ": no valid depth in the " + side_name + " hand's box at " + where(i) + ", " +
          what + " (nor within " + std::to_string(options.max_gap_frames) +
          " frames of it): check that the depth frames are aligned to the colour camera and the "
          "hand is within the depth range");
    }
  }

  // --- Waypoints: h_interaction, h_end, and h_mid half way along the arc length. ---
  prior.frame_interaction = first_frame + i0;
  prior.frame_end = first_frame + i1;
  prior.t_interaction_s = prior.track[i0].t_s;
  prior.t_end_s = prior.track[i1].t_s;
  prior.h_interaction_B = p_B[i0];
  prior.h_end_B = p_B[i1];
  {
    std::vector<int> valid;
    for (int i = i0; i <= i1; ++i) {
      if (p_B[i].allFinite()) valid.push_back(i);
    }
    const ArcPoint mid = HalfWayAlong(prior.track, valid, static_cast<int>(valid.size()) - 1);
    prior.h_mid_B = mid.p_B;
    prior.t_mid_s = mid.t_s;
  }

  // --- f_map, orientation: yaw and pitch from the approach, roll from the wrist. ---
  {
    int far = -1;
    double far_distance = 0.0;
    for (int i = i0 - 1; i >= std::max(0, i0 - options.approach_max_frames); --i) {
      if (!p_B[i].allFinite()) continue;
      const double d = (prior.h_interaction_B - p_B[i]).norm();
      if (d > far_distance) {
        far = i;
        far_distance = d;
      }
      if (d >= options.approach_distance_m) break;
    }
    if (far >= 0 && far_distance >= options.min_approach_m) {
      // The principal direction of the track from `far` to the contact (a least-squares line
      // through every position, not only the two ends: each is noisy by a few mm), pointing
      // towards the contact.
      std::vector<Vector3d> points;
      for (int i = far; i <= i0; ++i) {
        if (p_B[i].allFinite()) points.push_back(p_B[i]);
      }
      Vector3d mean = Vector3d::Zero();
      for (const Vector3d& q : points) mean += q;
      mean /= static_cast<double>(points.size());
      Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
      for (const Vector3d& q : points) scatter += (q - mean) * (q - mean).transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
      Vector3d d = eig.eigenvectors().col(2);  // the largest eigenvalue's
      const Vector3d chord = prior.h_interaction_B - p_B[far];
      if (d.dot(chord) < 0) d = -d;
      prior.approach_B = d.normalized();
      prior.approach_from_track = true;
    }
    prior.orientation_from = prior.approach_from_track ? "approach" : "neutral";
    Vector3d d = prior.approach_B;
    if (options.orientation_from_surface && !depth_at_interaction.empty()) {
      const HandDetection* h = hand_of[i0];
      const std::optional<SurfaceFit> fit =
          FitSurfaceAround(depth_at_interaction, camera, X_BC, prior.h_interaction_B,
                           h != nullptr ? h->bbox_px : std::array<double, 4>{0, 0, 0, 0},
                           prior.approach_B, options);
      if (fit) {
        prior.surface_normal_B = fit->normal_B;
        prior.surface_inliers = fit->inliers;
        const double tilt = std::asin(std::clamp(std::abs(fit->normal_B.z()), 0.0, 1.0));
        const double facing = std::abs(fit->normal_B.dot(prior.approach_B));
        if (fit->inliers >= options.surface_min_inliers && tilt <= options.surface_max_tilt_rad &&
            facing >= std::cos(options.surface_max_from_approach_rad)) {
          d = -fit->normal_B;
          prior.orientation_from = "surface";
        }
      }
    }
    prior.yaw_rad = WrapAngle(std::atan2(d.x(), -d.y()), options.yaw_min_rad);
    prior.pitch_rad = std::asin(std::clamp(d.z(), -1.0, 1.0));
  }
  {
    // The knuckle line (MANO's z axis, assumed) is the axis of a grasped handle; the gripper's
    // fingers close across it. At roll 0 they close horizontally (c0), around a handle along u0;
    // the roll turns u0 onto the knuckle line about the pointing direction. A two-finger gripper
    // is the same turned by π, so rolls are averaged as doubled angles.
    const GripperAxes g = AxesAt(prior.yaw_rad, prior.pitch_rad);
    double sum_sin = 0.0, sum_cos = 0.0;
    int used = 0;
    for (int i = i0; i <= i1; ++i) {
      const HandDetection* h = hand_of[i];
      if (h == nullptr || !h->wrist_axis_angle_C) continue;
      const Vector3d k_B =
          R_BC * RotationExp(*h->wrist_axis_angle_C) * Vector3d::UnitZ();
      const Vector3d k_perp = k_B - k_B.dot(g.pointing) * g.pointing;
      // A knuckle line within ~15 degrees of the pointing direction says nothing about the roll.
      if (k_perp.norm() < 0.25) continue;
      const double roll = std::atan2(-k_perp.dot(g.closing), k_perp.dot(g.up));
      sum_sin += std::sin(2.0 * roll);
      sum_cos += std::cos(2.0 * roll);
      ++used;
    }
    if (used > 0 && std::hypot(sum_sin, sum_cos) > 1e-9) {
      prior.roll_rad = 0.5 * std::atan2(sum_sin, sum_cos);
      prior.roll_from_wrist = true;
    }
  }

  // --- f_map, gripper: closed when the segment is mostly object contact. ---
  {
    int detected = 0, contact = 0;
    for (int i = i0; i <= i1; ++i) {
      if (hand_of[i] == nullptr) continue;
      ++detected;
      if (IsObjectContact(hand_of[i]->state)) ++contact;
    }
    prior.grasp_contact_fraction = detected > 0 ? static_cast<double>(contact) / detected : 0.0;
    prior.grasp = detected > 0 && prior.grasp_contact_fraction >= options.grasp_fraction;
  }

  const Vector3d& a = prior.h_interaction_B;
  const Vector3d& m = prior.h_mid_B;
  const Vector3d& e = prior.h_end_B;
  prior.psi.v = {a.x(),
                 a.y(),
                 a.z(),
                 m.x(),
                 m.y(),
                 m.z(),
                 e.x(),
                 e.y(),
                 e.z(),
                 prior.yaw_rad,
                 prior.pitch_rad,
                 prior.roll_rad,
                 prior.grasp ? 1.0 : 0.0};
  return prior;
}

std::filesystem::path FramePath(const std::filesystem::path& dir, int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", frame);
  return dir / name;
}

HumanPrior ExtractHumanPriorFromFiles(const std::filesystem::path& detections_jsonl,
                                      const std::filesystem::path& depth_dir,
                                      const std::filesystem::path& camera_yaml,
                                      const std::filesystem::path& calibration_yaml,
                                      const PriorOptions& options) {
  const Detections detections = LoadDetectionsJsonl(detections_jsonl);
  const CameraModel camera = calibration::LoadCameraYaml(camera_yaml);
  const calibration::StoredCalibration calibration =
      calibration::LoadCalibrationYaml(calibration_yaml);
  if (calibration.camera.width_px != camera.width_px ||
      calibration.camera.height_px != camera.height_px) {
    throw std::invalid_argument(calibration_yaml.string() + ": field 'camera': image size " +
                                std::to_string(calibration.camera.width_px) + "x" +
                                std::to_string(calibration.camera.height_px) + " differs from " +
                                camera_yaml.string() + "'s " + std::to_string(camera.width_px) +
                                "x" + std::to_string(camera.height_px) +
                                ": the calibration is of another camera or resolution");
  }
  if (!std::filesystem::is_directory(depth_dir)) {
    throw std::invalid_argument(depth_dir.string() + ": not a folder of depth frames");
  }
  std::map<int, int> line_of_frame;
  for (const DetectionFrame& f : detections.frames) line_of_frame[f.frame] = f.line;
  const auto depth = [&](int frame) {
    const std::filesystem::path path = FramePath(depth_dir, frame);
    const std::string need = " (frame " + std::to_string(frame) + ", needed by " +
                             detections_jsonl.string() + ":" +
                             std::to_string(line_of_frame[frame]) + ")";
    if (!std::filesystem::exists(path)) {
      throw std::invalid_argument(path.string() + ": depth frame not found" + need);
    }
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_ANYDEPTH);
    if (image.empty()) throw std::invalid_argument(path.string() + ": cannot read a PNG" + need);
    if (image.type() != CV_16UC1) {
      throw std::invalid_argument(path.string() + ": not a 16-bit single-channel depth PNG (mm)" +
                                  need);
    }
    return image;
  };
  return ExtractHumanPrior(detections, depth, camera, calibration.X_BC, options);
}

void SavePriorYaml(const HumanPrior& prior, const std::filesystem::path& path) {
  const auto& v = prior.psi.v;
  YAML::Emitter out;
  // 12 significant digits: picometres and picoradians, and short numbers for people.
  out.SetDoublePrecision(12);
  out << YAML::Comment(
      "whirl prior: the human prior of one demonstration (docs/prior.md). psi is "
      "what the learner reads; the named parts repeat it.");
  out << YAML::BeginMap;
  auto numbers = [&out](const char* key, std::initializer_list<double> values) {
    out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double x : values) out << x;
    out << YAML::EndSeq;
  };
  out << YAML::Key << "psi" << YAML::Value << YAML::Flow << std::vector<double>(v.begin(), v.end());
  numbers("w_interaction", {v[0], v[1], v[2]});
  numbers("w_mid", {v[3], v[4], v[5]});
  numbers("w_end", {v[6], v[7], v[8]});
  numbers("yaw_pitch_roll", {v[9], v[10], v[11]});
  out << YAML::Key << "gripper" << YAML::Value << v[12];
  out << YAML::Key << "t_interaction" << YAML::Value << prior.t_interaction_s;
  out << YAML::Key << "t_end" << YAML::Value << prior.t_end_s;
  out << YAML::Key << "frame_interaction" << YAML::Value << prior.frame_interaction;
  out << YAML::Key << "frame_end" << YAML::Value << prior.frame_end;
  out << YAML::Key << "hand" << YAML::Value << HandSideName(prior.hand);
  out << YAML::Key << "orientation_from" << YAML::Value << prior.orientation_from;
  if (prior.reach.limited) {
    // Where the human's hand went, for a person reading the file; the learner reads psi.
    out << YAML::Key << "reach" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "limited_by" << YAML::Value << prior.reach.joint;
    out << YAML::Key << "frame_end" << YAML::Value << prior.reach.frame_end;
    out << YAML::Key << "t_end" << YAML::Value << prior.reach.t_end_s;
    out << YAML::Key << "kept_arc_fraction" << YAML::Value << prior.reach.kept_arc_fraction;
    numbers("human_w_mid", {prior.h_mid_B.x(), prior.h_mid_B.y(), prior.h_mid_B.z()});
    numbers("human_w_end", {prior.h_end_B.x(), prior.h_end_B.y(), prior.h_end_B.z()});
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  if (!out.good()) throw std::runtime_error(path.string() + ": " + out.GetLastError());
  WriteTextFileAtomically(path, std::string(out.c_str()) + "\n");
}

twin::Psi LoadPriorPsi(const std::filesystem::path& path) {
  const std::string file = path.string();
  const YAML::Node root = LoadYamlDocument(path);
  if (!root.IsMap()) throw std::invalid_argument(file + ": not a YAML mapping");
  auto numbers = [&](const char* key, size_t count) {
    const YAML::Node node = root[key];
    if (!node.IsSequence() || node.size() != count) {
      throw std::invalid_argument(file + ": field '" + key + "' must be a list of " +
                                  std::to_string(count) + " numbers");
    }
    std::vector<double> values;
    for (const auto& item : node) {
      try {
        values.push_back(item.as<double>());
      } catch (const YAML::Exception&) {
        throw std::invalid_argument(file + ": field '" + key +
                                    "' holds a value that is not a number");
      }
    }
    return values;
  };
  if (!root["psi"]) throw std::invalid_argument(file + ": missing field 'psi' (13 numbers)");
  const twin::Psi psi =
      twin::Psi::FromVector(numbers("psi", twin::kPsiSize), file + ": field 'psi'");
  const std::pair<const char*, int> parts[] = {
      {"w_interaction", 0}, {"w_mid", 3}, {"w_end", 6}, {"yaw_pitch_roll", 9}};
  auto check = [&](const char* key, double value, int index) {
    if (!(std::abs(value - psi.v[index]) <= 1e-9)) {
      throw std::invalid_argument(file + ": field '" + key + "' disagrees with 'psi' (psi[" +
                                  std::to_string(index) + "] = " + std::to_string(psi.v[index]) +
                                  ", " + key + " gives " + std::to_string(value) +
                                  "); psi is what the learner reads: edit both, or remove " + key);
    }
  };
  for (const auto& [key, offset] : parts) {
    if (!root[key]) continue;
    const std::vector<double> values = numbers(key, 3);
    for (int k = 0; k < 3; ++k) check(key, values[k], offset + k);
  }
  if (root["gripper"]) {
    double g = 0.0;
    try {
      g = root["gripper"].as<double>();
    } catch (const YAML::Exception&) {
      throw std::invalid_argument(file + ": field 'gripper' is not a number");
    }
    check("gripper", g, 12);
  }
  return psi;
}

void KeepWithinReach(HumanPrior& prior, const twin::RobotModel& robot, const twin::StretchIk& ik,
                     const Eigen::VectorXd& q_start, const ReachOptions& options) {
  if (!(options.margin_m >= 0.0) || !(options.margin_rad >= 0.0)) {
    throw std::invalid_argument("ReachOptions: margin_m and margin_rad must be >= 0");
  }
  if (!(options.retract_clearance_m >= 0.0)) {
    throw std::invalid_argument("ReachOptions: retract_clearance_m must be >= 0");
  }
  const twin::Psi& psi = prior.psi;
  // The joint whose range (less the margin) `p_BG` at Ψ's orientation leaves; "" when none.
  auto outside = [&](const Vector3d& p_BG) -> std::string {
    const twin::IkSolution s =
        ik.Solve({p_BG, psi.yaw_rad(), psi.pitch_rad(), psi.roll_rad()}, q_start);
    if (!s.solved) return "ik";
    for (const twin::Joint& j : robot.joints()) {
      if (j.q_index < 0 || !std::isfinite(j.lower) || !std::isfinite(j.upper)) continue;
      const double m = j.type == twin::JointType::kPrismatic ? options.margin_m : options.margin_rad;
      const double q = s.q[j.q_index];
      if (q < j.lower + m || q > j.upper - m) return j.name;
    }
    return "";
  };
  // The pointing direction at Ψ's wrist angles (as MakeTrajectory's): wrist roll -> grasp centre.
  Vector3d pointing = -Vector3d::UnitY();
  {
    const twin::IkSolution s = ik.Solve(
        {psi.w_interaction(), psi.yaw_rad(), psi.pitch_rad(), psi.roll_rad()}, q_start);
    if (!s.solved) return;
    const std::vector<Pose> X_BL = robot.ForwardKinematics(s.q);
    const int roll_link = robot.joints()[robot.JointIndex("joint_wrist_roll")].child_link;
    pointing = (X_BL[ik.grasp_link()].translation() - X_BL[roll_link].translation()).normalized();
  }
  // Joints move linearly along a line at a fixed orientation: the point and its retract suffice.
  auto limiting_joint = [&](const Vector3d& p_BG) -> std::string {
    std::string joint = outside(p_BG);
    if (joint.empty()) joint = outside(p_BG - options.retract_clearance_m * pointing);
    return joint;
  };
  if (limiting_joint(psi.w_mid()).empty() && limiting_joint(psi.w_end()).empty()) return;
  if (!outside(psi.w_interaction()).empty() || prior.track.empty()) return;

  const int first_frame = prior.track.front().frame;
  const int i0 = prior.frame_interaction - first_frame, i1 = prior.frame_end - first_frame;
  if (i0 < 0 || i1 >= static_cast<int>(prior.track.size()) || i1 <= i0) return;
  // The contact segment's track, and its last point before it first leaves the range.
  std::vector<int> valid;
  int last = -1;
  std::string joint;
  for (int i = i0; i <= i1; ++i) {
    const Vector3d& p = prior.track[i].p_BH;
    if (!p.allFinite()) continue;
    valid.push_back(i);
    if (!joint.empty()) continue;
    joint = limiting_joint(p);
    if (joint.empty()) last = static_cast<int>(valid.size()) - 1;
  }
  if (joint.empty()) {
    // Every track point is reachable but a waypoint is not (it is not a track point: never, as
    // extracted; a Ψ edited by hand): nothing to follow back along.
    return;
  }
  if (last <= 0) return;  // not even the first step after w_interaction is reachable
  const Vector3d end = prior.track[valid[last]].p_BH;
  const Vector3d mid = HalfWayAlong(prior.track, valid, last).p_B;
  for (int d = 0; d < 3; ++d) {
    prior.psi.v[3 + d] = mid[d];
    prior.psi.v[6 + d] = end[d];
  }
  prior.reach.limited = true;
  prior.reach.joint = joint;
  prior.reach.frame_end = prior.track[valid[last]].frame;
  prior.reach.t_end_s = prior.track[valid[last]].t_s;
  const double whole = ArcLength(prior.track, valid, static_cast<int>(valid.size()) - 1);
  prior.reach.kept_arc_fraction = whole > 0.0 ? ArcLength(prior.track, valid, last) / whole : 1.0;
}

}  // namespace whirl::learner
