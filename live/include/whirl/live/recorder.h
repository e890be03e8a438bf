#pragma once
/// @file Recording a person's demonstration with the robot's camera (`whirl record --connect`,
/// docs/live-training.md): colour and depth captured over the link at a steady rate until a
/// person stops it, written as it comes — frames/%06d.png, depth/%06d.png (16-bit mm),
/// frames.jsonl (per frame: index, t since the first frame, the robot's joints, any fields the
/// robot adds), camera.yaml — so that `whirl prior` can read it once the hand detector has run.
/// A frame is listed in frames.jsonl only once both of its images are on disk; recording.yaml,
/// written last, says the recording ended cleanly.

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "whirl/live/robot_session.h"

namespace whirl::live {

struct RecordOptions {
  /// Frames per second asked for; the link and the camera may give fewer (the summary says).
  double fps = 15.0;
  /// Stop after this long (s); 0: until `stop` is set.
  double max_seconds = 0.0;
  bool IsValid(std::string* why) const;
};

struct RecordSummary {
  int frames = 0;
  double seconds = 0.0;
  double rate_hz = 0.0;
};

/// One line of a recording's frames.jsonl, as RecordVideo wrote it.
struct RecordedFrameLine {
  int frame = 0;
  double t_s = 0.0;
  std::filesystem::path image;  // within the recording's folder
  /// Fields the robot added to the frame (a simulator's "sim"); an empty object for a real robot.
  nlohmann::json extra = nlohmann::json::object();
  std::string where;  // "<file>:<line>", for messages
};

/// Reads `folder`/frames.jsonl. Throws std::invalid_argument naming the file (and line) for a
/// folder that is not a recording, a malformed line or a recording without frames.
std::vector<RecordedFrameLine> ReadRecording(const std::filesystem::path& folder);

/// Records into `folder`, which must not exist. Throws std::invalid_argument for bad options or
/// an existing folder; link::LinkLost (or what CaptureFrame throws) when the robot is lost, after
/// which the frames recorded so far stay listed in frames.jsonl and recording.yaml is not
/// written. `log` gets a line a second.
RecordSummary RecordVideo(link::LinkRobot& robot, const twin::RobotModel& model, const std::filesystem::path& folder,
                          const RecordOptions& options, const std::atomic<bool>& stop,
                          const std::function<void(const std::string&)>& log = {});

}  // namespace whirl::live
