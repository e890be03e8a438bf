#pragma once
/// @file The hand-object detections of one human video: `detections.jsonl` (docs/file-formats.md,
/// "detections.jsonl and the depth folder"), one JSON object per video frame as the 100DOH
/// hand-object detector (Shan et al., CVPR 2020) writes it, optionally with FrankMocap's wrist
/// orientation per hand:
///
///   {"frame": 0, "t": 0.0,
///    "hands": [{"bbox": [x1, y1, x2, y2], "score": 0.98, "state": 3, "side": "R",
///               "offset": [mag, dx, dy], "wrist_axis_angle": [ax, ay, az]}],
///    "objects": [{"bbox": [x1, y1, x2, y2], "score": 0.9}]}
///
/// Pixels are those of the colour image the detector ran on (distorted, OpenCV's convention: the
/// centre of the top-left pixel is (0, 0)). Paper section "Extracting Hand Information".

#include <array>
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace whirl::prior {

/// 100DOH's contact state of a hand (the `state` field).
enum class ContactState : int {
  kNone = 0,
  kSelf = 1,
  kOtherPerson = 2,
  kPortableObject = 3,
  kStationaryObject = 4,
};

/// True for the states that mean the hand touches an object (3 portable, 4 stationary).
bool IsObjectContact(ContactState state);

enum class HandSide { kLeft, kRight };

/// "L" or "R", as in the `side` field.
const char* HandSideName(HandSide side);

struct HandDetection {
  /// [x1, y1, x2, y2] (px) with x1 <= x2 and y1 <= y2.
  std::array<double, 4> bbox_px{};
  /// Detector confidence in [0, 1].
  double score = 0.0;
  ContactState state = ContactState::kNone;
  HandSide side = HandSide::kRight;
  /// 100DOH's hand-to-object offset [mag, dx, dy] as the detector writes it: (dx, dy) is a unit
  /// vector in the image and the object's centre lies near the box centre + 1e4 * mag * (dx, dy)
  /// px (100DOH's demo). Kept for pictures; the prior does not use it.
  std::array<double, 3> offset{};
  /// FrankMocap's `pred_hand_pose[:3]`: the MANO wrist rotation R_CH as an axis-angle vector
  /// (rad) in the camera frame C, when the file gives one.
  std::optional<Eigen::Vector3d> wrist_axis_angle_C;

  /// The centre of the box (px).
  Eigen::Vector2d CentrePx() const;
};

struct ObjectDetection {
  /// [x1, y1, x2, y2] (px).
  std::array<double, 4> bbox_px{};
  double score = 0.0;
};

/// One line of detections.jsonl. A frame without hands is valid (a missed detection).
struct DetectionFrame {
  /// Index of the video frame (0-based); the depth frame of the same index is `%06d.png`.
  int frame = 0;
  /// Time since the start of the video (s).
  double t_s = 0.0;
  std::vector<HandDetection> hands;
  std::vector<ObjectDetection> objects;
  /// 1-based line of the file it came from (0 when made in memory), for messages.
  int line = 0;
};

struct Detections {
  /// The file the frames came from ("" when made in memory), for messages.
  std::filesystem::path source;
  /// Frames in file order: frame indices strictly increase (gaps are frames the detector did not
  /// process), t never decreases.
  std::vector<DetectionFrame> frames;
};

/// Reads detections.jsonl. Blank lines are skipped; `objects` may be absent (no objects), every
/// other field above is required except `wrist_axis_angle` (absent or null: none). Throws
/// std::invalid_argument naming the file and line (and the field) for a file that cannot be read,
/// invalid JSON, a missing or wrongly typed field, a value out of range (state outside 0..4, side
/// other than "L"/"R", score outside [0, 1], x2 < x1 or y2 < y1, a negative frame), frames out
/// of order (a frame index not above the previous one, or t below the previous t), or a file
/// without frames.
Detections LoadDetectionsJsonl(const std::filesystem::path& path);
/// The same from a stream (lines as in the file); `source` names it in messages.
Detections ParseDetectionsJsonl(std::istream& in, const std::filesystem::path& source);

/// One frame as its detections.jsonl line (one JSON object, no newline), as SaveDetectionsJsonl
/// writes it.
std::string DetectionsJsonLine(const DetectionFrame& frame);

/// Writes detections in the same format (one line per frame; a temporary and a rename, so a crash
/// never leaves half a file). Throws std::runtime_error when the file cannot be written.
void SaveDetectionsJsonl(const Detections& detections, const std::filesystem::path& path);

}  // namespace whirl::prior
