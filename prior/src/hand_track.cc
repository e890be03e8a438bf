#include "phases.h"

#include <algorithm>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "whirl/prior/savitzky_golay.h"

namespace whirl::prior::internal {
namespace {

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

}  // namespace

std::string FrameGrid::Where(int i) const {
  const DetectionFrame* f = line_of[i];
  std::string s = "frame " + std::to_string(first_frame + i);
  if (f != nullptr && f->line > 0) s += " (" + source + ":" + std::to_string(f->line) + ")";
  return s;
}

FrameGrid MakeFrameGrid(const Detections& detections) {
  FrameGrid grid;
  grid.source = detections.source.empty() ? std::string("detections") : detections.source.string();
  const std::string& source = grid.source;
  if (detections.frames.empty()) throw std::invalid_argument(source + ": holds no frames");
  for (size_t i = 1; i < detections.frames.size(); ++i) {
    if (detections.frames[i].frame <= detections.frames[i - 1].frame ||
        detections.frames[i].t_s < detections.frames[i - 1].t_s) {
      throw std::invalid_argument(source + ": frames out of order at frame " +
                                  std::to_string(detections.frames[i].frame));
    }
  }

  const int first_frame = detections.frames.front().frame;
  const int n = detections.frames.back().frame - first_frame + 1;
  constexpr int kMaxFrames = 10'000'000;  // 3.8 days at 30 fps: a larger span is a broken index
  if (n > kMaxFrames) {
    throw std::invalid_argument(source + ": frame indices span " + std::to_string(n) +
                                " frames; more than " + std::to_string(kMaxFrames));
  }
  grid.first_frame = first_frame;
  grid.n = n;
  grid.line_of.assign(n, nullptr);
  for (const DetectionFrame& f : detections.frames) grid.line_of[f.frame - first_frame] = &f;
  return grid;
}

HandSide ChooseHand(const Detections& detections, const PriorOptions& options,
                    const std::string& source, SideStats* chosen) {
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
  *chosen = stats[side];
  return side;
}

std::vector<const HandDetection*> TrackHand(const FrameGrid& grid, HandSide side,
                                            const PriorOptions& options,
                                            std::vector<PriorTrackSample>& track) {
  const int n = grid.n, first_frame = grid.first_frame;
  const std::vector<const DetectionFrame*>& line_of = grid.line_of;
  track.resize(n);
  std::vector<const HandDetection*> hand_of(n, nullptr);
  const HandDetection* last_hand = nullptr;
  int last_index = -1;
  for (int i = 0; i < n; ++i) {
    PriorTrackSample& s = track[i];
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
    for (int i = 0; i < n; ++i) t[i] = track[i].t_s;
    FillGaps(t, n, [&](int i) { return line_of[i] == nullptr; });
    for (int i = 0; i < n; ++i) track[i].t_s = t[i];
  }
  {
    std::vector<double> c(n);
    for (int i = 0; i < n; ++i) c[i] = track[i].contact;
    FillGaps(c, options.max_gap_frames, [&](int i) { return hand_of[i] == nullptr; });
    const std::vector<double> smoothed =
        SavitzkyGolaySmooth(c, options.sg_window_frames, options.sg_order);
    for (int i = 0; i < n; ++i) {
      track[i].contact = c[i];
      track[i].contact_smoothed = smoothed[i];
    }
  }
  return hand_of;
}

}  // namespace whirl::prior::internal
