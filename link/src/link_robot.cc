// A twin::Robot over the link: execute, wait on the state stream, fetch the result.

#include <algorithm>
#include <chrono>
#include <future>

#include "whirl/link/client.h"
#include "whirl/link/twin_wire.h"

namespace whirl::link {

using nlohmann::json;

namespace {

// The robot's joints are the model's (and the gripper), no more and no fewer: the learner's twin
// screens for this robot, and a joint it does not model could move unscreened.
void RequireModelJoints(const twin::RobotModel& model, const RobotDescription& robot, const std::string& where) {
  const RobotDescription expected = DescribeModel(model, json());
  for (const JointLimits& j : expected.joints) {
    if (robot.Find(j.name) == nullptr) {
      throw std::invalid_argument(where + ": the robot has no joint '" + j.name + "', which the twin's model (" +
                                  model.name() + ") moves");
    }
  }
  for (const JointLimits& j : robot.joints) {
    if (expected.Find(j.name) == nullptr) {
      throw std::invalid_argument(where + ": the robot reports a joint '" + j.name + "' that the twin's model (" +
                                  model.name() + ") lacks: the twin cannot screen its motion");
    }
  }
}

bool Retryable(ErrorCode code) {
  return code == ErrorCode::kNoSession || code == ErrorCode::kStaleSeq || code == ErrorCode::kExpired;
}

}  // namespace

LinkRobot::LinkRobot(const twin::RobotModel& model, const ClientOptions& options) : model_(model), client_(options) {
  client_.Connect();
  RequireModelJoints(model_, client_.robot(), "robot at " + options.connect);
  capture_camera_ = CameraFromInfoJson(client_.hello().value("camera", json()));
  const json episode = client_.hello().value("episode_camera", json());
  camera_ = episode.is_null() ? capture_camera_ : CameraFromInfoJson(episode);
}

std::string LinkRobot::name() const { return "stretch:" + client_.robot().name; }

std::optional<Eigen::VectorXd> LinkRobot::ReportedPositions() {
  const auto idle = [](const RobotState& state) { return !state.moving; };
  std::optional<RobotState> s;
  try {
    if (!client_.connected()) client_.Connect();
    s = client_.WaitForState(idle, 5.0);
  } catch (const LinkLost&) {
    // Between episodes nothing is lost yet: reach the robot again (for reconnect_s), or give up.
    client_.Connect();
    s = client_.WaitForState(idle, 5.0);
  }
  if (!s) throw LinkLost("the robot at " + client_.options().connect + " is still moving after 5 s (another session?)");
  std::vector<std::string> names;
  std::vector<double> reading;
  for (const auto& [name, q] : s->joints) {
    names.push_back(name);
    reading.push_back(q);
  }
  return ModelPositions(model_, names, reading);
}

twin::RobotVideo LinkRobot::Execute(const twin::ScreenedTrajectory& screened, std::uint64_t episode_seed) {
  last_success_.reset();
  if (interrupted_) throw Interrupted("interrupted: the session was stopped before this episode");
  const twin::Trajectory& trajectory = screened.trajectory();
  const json fields = {{"trajectory", ToJson(ToWire(model_, trajectory))},
                       {"sim", SimFields(trajectory, episode_seed)}};
  Reply accepted;
  for (int attempt = 0;; ++attempt) {
    if (!client_.connected()) client_.Connect();
    try {
      accepted = client_.Request(MessageType::kExecute, fields, -1, /*ttl=*/true);
    } catch (const LinkLost&) {
      if (attempt > 0) throw;
      client_.Connect();  // the robot side went away before it accepted: reach it again, once
      continue;
    }
    const auto refusal = RefusalOf(accepted.header);
    if (!refusal) break;
    const std::string why = std::string(ToString(refusal->code)) + ": " + refusal->message;
    if (Retryable(refusal->code) && attempt == 0) {
      client_.Connect();
      continue;
    }
    if (refusal->code == ErrorCode::kRunstopped || refusal->code == ErrorCode::kNotHomed || Retryable(refusal->code)) {
      throw LinkLost("the robot cannot execute now: " + why);
    }
    twin::RobotVideo refused;
    refused.stopped = true;
    refused.stop_reason = "refused by the robot: " + why;
    return refused;
  }
  const std::int64_t seq = accepted.header["seq"].get<std::int64_t>();
  // The frames are fetched as the robot records them, so that only the last few remain when it
  // stops. The robot's own motion time and slack for a slow start bound the wait; a robot still
  // moving after that is stopped.
  const double limit_s = 2.0 * trajectory.duration_s() + 60.0;
  const auto started = std::chrono::steady_clock::now();
  twin::RobotVideo video;
  bool stop_sent = false;
  for (;;) {
    const std::size_t have = video.t_s.size();
    const double left = limit_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const auto s = client_.WaitForState(
        [&](const RobotState& st) {
          if (interrupted_ && !stop_sent) return true;
          return st.episode_seq == seq && (!st.moving || static_cast<std::size_t>(st.frames) > have);
        },
        stop_sent ? 5.0 : std::max(0.0, left));
    if (interrupted_ && !stop_sent) {
      client_.Request(MessageType::kStop);
      stop_sent = true;
      continue;
    }
    if (!s && !stop_sent) {
      client_.Request(MessageType::kStop);
      stop_sent = true;
      continue;
    }
    if (Fetch(seq, /*partial=*/s && s->moving, &video)) break;
    if (!s) throw LinkLost("the robot still moves 5 s after `stop`");
  }
  if (interrupted_) {
    char at[32];
    std::snprintf(at, sizeof(at), "%.1f s", video.t_s.empty() ? 0.0 : video.t_s.back());
    throw Interrupted(std::string("interrupted: the robot was stopped ") + at + " into the episode (" +
                      video.stop_reason + ")");
  }
  return video;
}

// The episode's frames from those `video` has on; true when the episode is complete (its stop
// reason and the simulator's success label read).
bool LinkRobot::Fetch(std::int64_t execute_seq, bool partial, twin::RobotVideo* video) {
  const std::size_t from = video->t_s.size();
  const Reply r = client_.Request(MessageType::kResult,
                                  {{"execute_seq", execute_seq}, {"from_frame", from}, {"partial", partial}},
                                  client_.options().result_timeout_s);
  if (const auto refusal = RefusalOf(r.header)) {
    throw LinkLost("the robot did not give episode " + std::to_string(execute_seq) + "'s result: " +
                   ToString(refusal->code) + ": " + refusal->message);
  }
  const json& h = r.header;
  const std::string where = "result of episode " + std::to_string(execute_seq);
  if (!h.contains("t") || !h["t"].is_array() || !h.contains("q") || !h["q"].is_array() ||
      h["q"].size() != h["t"].size() || r.frames.size() != 2 * h["t"].size() || !h.contains("complete") ||
      !h["complete"].is_boolean()) {
    throw std::invalid_argument(where + ": needs lists 't' and 'q' of one length, 'complete', and two frames per entry");
  }
  std::vector<std::string> joints;
  if (h.contains("joints")) joints = h["joints"].get<std::vector<std::string>>();
  for (std::size_t i = 0; i < h["t"].size(); ++i) {
    const std::string frame = where + ", frame " + std::to_string(from + i);
    video->t_s.push_back(h["t"][i].get<double>());
    video->q_robot.push_back(ModelPositions(model_, joints, h["q"][i].get<std::vector<double>>()));
    // Colour and depth decoded side by side (the last frame's decoding is what the learner waits for).
    auto colour = std::async(std::launch::async, [&] { return DecodePng(r.frames[2 * i], CV_8UC3, frame + " colour"); });
    video->depth.push_back(DecodePng(r.frames[2 * i + 1], CV_16UC1, frame + " depth"));
    video->colour.push_back(colour.get());
  }
  if (!h["complete"].get<bool>()) return false;
  video->stopped = h.value("stopped", false);
  if (video->stopped && h.contains("stop_reason") && h["stop_reason"].is_string()) {
    video->stop_reason = h["stop_reason"].get<std::string>();
  }
  if (h.contains("sim") && h["sim"].is_object() && h["sim"].contains("success") && h["sim"]["success"].is_boolean()) {
    last_success_ = h["sim"]["success"].get<bool>();
  }
  return true;
}

}  // namespace whirl::link
