#pragma once
/// @file The Stretch link, protocol v1 (docs/robot-link.md): the messages between the learner and a
/// robot — the real Stretch's bridge or `whirl sim serve` — and the checks every robot side makes
/// before it acts on one. Pure values: no sockets here (link/server.h and link/client.h carry
/// them over ZeroMQ). Nothing in this file throws on what arrives from a network: a message that
/// breaks a rule becomes a Refusal with the rule's code and a message that names the field.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace whirl::link {

inline constexpr int kProtocolVersion = 1;
inline constexpr int kDefaultCommandPort = 4710;
inline constexpr int kDefaultStatePort = 4711;
/// A header above this size, or a binary frame above the next, is refused as bad_message before
/// it is parsed or copied.
inline constexpr std::size_t kMaxHeaderBytes = std::size_t{1} << 20;
inline constexpr std::size_t kMaxFrameBytes = std::size_t{64} << 20;
inline constexpr int kMaxFrames = 4096;
/// The gripper's joint on the wire: 0 open, 1 closed (a command; closed when >= 0.5), at most
/// kGripperMaxSpeed per s (it may change state in 0.1 s at the fastest). An execute's first
/// point is not checked against its reading (bad_start).
inline constexpr const char* kGripperJoint = "gripper";
inline constexpr double kGripperMaxSpeed = 10.0;
/// The robot stops every joint when its session has been silent this long while moving.
inline constexpr double kWatchdogS = 0.5;
/// The learner's heartbeat period (≥ 10 Hz) and the state stream's (≥ 20 Hz).
inline constexpr double kHeartbeatPeriodS = 0.05;
inline constexpr double kStatePeriodS = 0.025;

/// Why a request was refused. The codes are the protocol's; their strings are what goes on the wire.
enum class ErrorCode {
  kBadMessage,   // not JSON, too large, a missing or ill-typed field, an unknown type
  kBadVersion,   // "v" is not kProtocolVersion
  kNoSession,    // no hello yet, or another session's name
  kStaleSeq,     // seq not above the session's last
  kExpired,      // older than its ttl_s on the robot's clock
  kNotHomed,     // execute before the robot is homed
  kRunstopped,   // execute while the runstop is pressed
  kOutOfRange,   // a point outside a joint's limits (refused, never clipped)
  kTooFast,      // a segment above a joint's maximum speed
  kBusy,         // execute while a trajectory is running
  kBadStart,     // an execute whose first point is not where the robot is
};
const char* ToString(ErrorCode code);
std::optional<ErrorCode> ParseErrorCode(std::string_view text);

struct Refusal {
  ErrorCode code = ErrorCode::kBadMessage;
  std::string message;
};

enum class MessageType { kHello, kHeartbeat, kExecute, kResult, kCapture, kStop, kBye };
const char* ToString(MessageType type);
std::optional<MessageType> ParseMessageType(std::string_view text);

/// Frame 0 of every request: {"v": 1, "session": text, "seq": n, "type": T, "t": s (optional,
/// the robot's clock), "ttl_s": s (optional), "frames": n (optional: binary frames that follow),
/// ...type-specific fields}.
struct Header {
  int version = kProtocolVersion;
  std::string session;
  std::int64_t seq = 0;
  MessageType type = MessageType::kHeartbeat;
  std::optional<double> t_s;
  std::optional<double> ttl_s;
  int frames = 0;
  nlohmann::json fields;  // the whole header object
};

struct Request {
  Header header;
  std::vector<std::string> frames;
};

/// One request from its multipart message. Checks sizes first (nothing above the limits is
/// parsed), then that frame 0 is a JSON object with the header's fields of the right types, a
/// known type and version 1, and that the number of binary frames is the one the header lists.
/// Returns the refusal (bad_message or bad_version) instead of throwing.
std::optional<Refusal> ParseRequest(const std::vector<std::string_view>& parts, Request* out);

/// The header of a request, for the client: {"v", "session", "seq", "type"} plus `fields`.
nlohmann::json MakeHeader(const std::string& session, std::int64_t seq, MessageType type,
                          nlohmann::json fields = nlohmann::json::object());

/// Replies: {"v": 1, "seq": n, "ok": true, ...fields} or {"v": 1, "seq": n, "ok": false,
/// "error": {"code": C, "message": text}}.
nlohmann::json ReplyOk(std::int64_t seq, nlohmann::json fields = nlohmann::json::object());
nlohmann::json ReplyRefused(std::int64_t seq, const Refusal& refusal);
/// The refusal in a reply, if it is one; bad_message when the reply itself is malformed.
std::optional<Refusal> RefusalOf(const nlohmann::json& reply);

/// A session's order and freshness: `hello` opens (or reopens) a session; every other request
/// must name it, carry a seq above the last one admitted, and, when it has t_s and ttl_s, be no
/// older than ttl_s at `now_s` on the robot's clock.
class SessionGate {
 public:
  std::optional<Refusal> Admit(const Header& header, double now_s);
  const std::string& session() const { return session_; }
  std::int64_t last_seq() const { return last_seq_; }
  bool open() const { return open_; }
  void Close() { open_ = false; }

 private:
  bool open_ = false;
  std::string session_;
  std::int64_t last_seq_ = -1;
};

/// What a robot says about itself in its hello reply: its joints (the gripper is one of them),
/// with limits and maximum speeds.
struct JointLimits {
  std::string name;
  double lower = 0, upper = 0;  // m or rad; ±infinity when unbounded (null on the wire)
  double max_speed = 0;         // m/s or rad/s
};
struct RobotDescription {
  std::string name;
  std::vector<JointLimits> joints;
  nlohmann::json camera;  // camera_info fields (docs/file-formats.md, camera.yaml): `capture`'s frames
  /// The camera_info of the episodes' frames (`result`) when the robot records them smaller than
  /// it captures (the same camera scaled); null: the same as `camera`.
  nlohmann::json episode_camera;
  const JointLimits* Find(std::string_view joint) const;
};
nlohmann::json ToJson(const RobotDescription& robot);
/// Throws std::invalid_argument naming the field (used on the client, on the robot's own reply).
RobotDescription RobotDescriptionFromJson(const nlohmann::json& j);

/// An execute's trajectory: {"joints": [names], "points": [{"t": s, "q": [positions]}]}, t from 0
/// strictly increasing, one position per named joint.
struct JointTrajectory {
  std::vector<std::string> joints;
  struct Point {
    double t_s = 0;
    std::vector<double> q;
  };
  std::vector<Point> points;
};
nlohmann::json ToJson(const JointTrajectory& trajectory);
/// Reads and checks a trajectory against the robot: bad_message for a malformed one or a joint
/// the robot does not have, out_of_range for a point outside a joint's limits, too_fast for a
/// segment above a joint's maximum speed (each naming the point and the joint). Nothing is clipped.
std::optional<Refusal> ParseTrajectory(const nlohmann::json& j, const RobotDescription& robot,
                                       JointTrajectory* out);

/// The state stream's message: {"type": "state", "t": s, "joints": {name: position}, "moving",
/// "homed", "runstopped", "stop_reason": null or text, "last_seq": n, "episode_seq": n, "frames": n}.
struct RobotState {
  double t_s = 0;
  std::map<std::string, double> joints;
  bool moving = false;
  bool homed = false;
  bool runstopped = false;
  std::optional<std::string> stop_reason;
  std::int64_t last_seq = -1;
  /// The seq of the last execute the robot accepted (-1: none yet in this session).
  std::int64_t episode_seq = -1;
  /// Frames the robot has recorded so far in that episode (the learner fetches them as they come).
  int frames = 0;
};
nlohmann::json ToJson(const RobotState& state);
/// Throws std::invalid_argument naming the field.
RobotState RobotStateFromJson(const nlohmann::json& j);

}  // namespace whirl::link
