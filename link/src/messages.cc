// The protocol's typed payloads: the robot's description, an execute's trajectory and its checks,
// the state stream's message.

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "whirl/link/protocol.h"

#include "refusal.h"

namespace whirl::link {
namespace {

using nlohmann::json;

using internal::Bad;

// Client-side readers of the robot's own messages: a malformed one is an error naming the field.
const json& Require(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw std::invalid_argument(where + ": missing field '" + key + "'");
  return j[key];
}

double RequireNumber(const json& j, const char* key, const std::string& where) {
  const json& v = Require(j, key, where);
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    throw std::invalid_argument(where + ": field '" + key + "' must be a finite number");
  }
  return v.get<double>();
}

bool RequireBool(const json& j, const char* key, const std::string& where) {
  const json& v = Require(j, key, where);
  if (!v.is_boolean()) throw std::invalid_argument(where + ": field '" + key + "' must be true or false");
  return v.get<bool>();
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// A joint limit: a finite number, or null for unbounded (`unbounded`).
double RequireBound(const json& j, const char* key, double unbounded, const std::string& where) {
  if (Require(j, key, where).is_null()) return unbounded;
  return RequireNumber(j, key, where);
}

std::string RequireString(const json& j, const char* key, const std::string& where) {
  const json& v = Require(j, key, where);
  if (!v.is_string()) throw std::invalid_argument(where + ": field '" + key + "' must be a string");
  return v.get<std::string>();
}

std::string PointName(std::size_t i, const std::string& joint) {
  return "points[" + std::to_string(i) + "] " + joint;
}

constexpr double kLimitSlack = 1e-9;

// Each point within the joints' limits, each segment within their speeds.
std::optional<Refusal> CheckLimits(const JointTrajectory& t, const std::vector<const JointLimits*>& limits) {
  for (std::size_t i = 0; i < t.points.size(); ++i) {
    for (std::size_t k = 0; k < limits.size(); ++k) {
      const double q = t.points[i].q[k];
      // 1e-9 of slack (m or rad) for the sender's rounding, as the twin's screen allows; nothing more.
      if (q < limits[k]->lower - kLimitSlack || q > limits[k]->upper + kLimitSlack) {
        char buf[160];
        std::snprintf(buf, sizeof(buf), ": %.6g outside [%.6g, %.6g]", q, limits[k]->lower, limits[k]->upper);
        return Refusal{ErrorCode::kOutOfRange, PointName(i, limits[k]->name) + buf};
      }
      if (i == 0) continue;
      const double dt = t.points[i].t_s - t.points[i - 1].t_s;
      const double speed = std::abs(q - t.points[i - 1].q[k]) / dt;
      // A relative tolerance of 1e-9 for the rounding of the sender's timing, nothing more.
      if (speed > limits[k]->max_speed * (1 + 1e-9)) {
        char buf[160];
        std::snprintf(buf, sizeof(buf), ": %.6g per s from the point before, above the maximum %.6g", speed,
                      limits[k]->max_speed);
        return Refusal{ErrorCode::kTooFast, PointName(i, limits[k]->name) + buf};
      }
    }
  }
  return std::nullopt;
}

std::optional<Refusal> ReadPoints(const json& points, std::size_t n_joints, JointTrajectory* out) {
  if (!points.is_array() || points.empty()) return Bad("trajectory.points: must be a non-empty list");
  out->points.clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const json& p = points[i];
    const std::string where = "trajectory.points[" + std::to_string(i) + "]";
    if (!p.is_object() || !p.contains("t") || !p["t"].is_number() || !p.contains("q") || !p["q"].is_array()) {
      return Bad(where + ": must be {\"t\": s, \"q\": [positions]}");
    }
    JointTrajectory::Point point;
    point.t_s = p["t"].get<double>();
    if (!std::isfinite(point.t_s) || point.t_s < 0) return Bad(where + ".t: must be finite and >= 0");
    if (i > 0 && !(point.t_s > out->points.back().t_s)) return Bad(where + ".t: must be above the point before");
    if (p["q"].size() != n_joints) {
      return Bad(where + ".q: " + std::to_string(p["q"].size()) + " positions for " + std::to_string(n_joints) +
                 " joints");
    }
    for (const json& q : p["q"]) {
      if (!q.is_number() || !std::isfinite(q.get<double>())) return Bad(where + ".q: every position must be a finite number");
      point.q.push_back(q.get<double>());
    }
    out->points.push_back(std::move(point));
  }
  return std::nullopt;
}

}  // namespace

const JointLimits* RobotDescription::Find(std::string_view joint) const {
  for (const JointLimits& j : joints) {
    if (j.name == joint) return &j;
  }
  return nullptr;
}

json ToJson(const RobotDescription& robot) {
  json joints = json::array();
  for (const JointLimits& j : robot.joints) {
    // An unbounded limit (a continuous joint, the base's travel) is null on the wire.
    const auto bound = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    joints.push_back({{"name", j.name}, {"lower", bound(j.lower)}, {"upper", bound(j.upper)}, {"max_speed", j.max_speed}});
  }
  json j = {{"name", robot.name}, {"joints", joints}, {"camera", robot.camera}};
  if (!robot.episode_camera.is_null()) j["episode_camera"] = robot.episode_camera;
  return j;
}

RobotDescription RobotDescriptionFromJson(const json& j) {
  RobotDescription r;
  r.name = RequireString(j, "name", "robot");
  const json& joints = Require(j, "joints", "robot");
  if (!joints.is_array()) throw std::invalid_argument("robot: field 'joints' must be a list");
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const std::string where = "robot.joints[" + std::to_string(i) + "]";
    JointLimits l;
    l.name = RequireString(joints[i], "name", where);
    l.lower = RequireBound(joints[i], "lower", -kInf, where);
    l.upper = RequireBound(joints[i], "upper", kInf, where);
    l.max_speed = RequireNumber(joints[i], "max_speed", where);
    if (!(l.lower <= l.upper) || !(l.max_speed > 0)) {
      throw std::invalid_argument(where + ": needs lower <= upper and max_speed > 0");
    }
    r.joints.push_back(std::move(l));
  }
  r.camera = j.value("camera", json());
  r.episode_camera = j.value("episode_camera", json());
  return r;
}

json ToJson(const JointTrajectory& trajectory) {
  json points = json::array();
  for (const auto& p : trajectory.points) points.push_back({{"t", p.t_s}, {"q", p.q}});
  return {{"joints", trajectory.joints}, {"points", points}};
}

std::optional<Refusal> ParseTrajectory(const json& j, const RobotDescription& robot, JointTrajectory* out) {
  if (!j.is_object()) return Bad("trajectory: must be an object");
  const auto joints = j.find("joints");
  if (joints == j.end() || !joints->is_array() || joints->empty()) {
    return Bad("trajectory.joints: must be a non-empty list of joint names");
  }
  JointTrajectory t;
  std::vector<const JointLimits*> limits;
  for (const json& name : *joints) {
    if (!name.is_string()) return Bad("trajectory.joints: every name must be a string");
    const JointLimits* l = robot.Find(name.get<std::string>());
    if (l == nullptr) return Bad("trajectory.joints: this robot has no joint '" + name.get<std::string>() + "'");
    for (const std::string& seen : t.joints) {
      if (seen == l->name) return Bad("trajectory.joints: '" + seen + "' named twice");
    }
    t.joints.push_back(l->name);
    limits.push_back(l);
  }
  if (!j.contains("points")) return Bad("trajectory.points: missing");
  if (auto r = ReadPoints(j["points"], t.joints.size(), &t)) return r;
  if (auto r = CheckLimits(t, limits)) return r;
  *out = std::move(t);
  return std::nullopt;
}

json ToJson(const RobotState& s) {
  return {{"type", "state"},
          {"t", s.t_s},
          {"joints", s.joints},
          {"moving", s.moving},
          {"homed", s.homed},
          {"runstopped", s.runstopped},
          {"stop_reason", s.stop_reason ? json(*s.stop_reason) : json(nullptr)},
          {"last_seq", s.last_seq},
          {"episode_seq", s.episode_seq},
          {"frames", s.frames}};
}

RobotState RobotStateFromJson(const json& j) {
  RobotState s;
  if (RequireString(j, "type", "state") != "state") throw std::invalid_argument("state: field 'type' must be 'state'");
  s.t_s = RequireNumber(j, "t", "state");
  const json& joints = Require(j, "joints", "state");
  if (!joints.is_object()) throw std::invalid_argument("state: field 'joints' must be a mapping");
  for (auto it = joints.begin(); it != joints.end(); ++it) {
    if (!it->is_number()) throw std::invalid_argument("state: joints." + it.key() + " must be a number");
    s.joints[it.key()] = it->get<double>();
  }
  s.moving = RequireBool(j, "moving", "state");
  s.homed = RequireBool(j, "homed", "state");
  s.runstopped = RequireBool(j, "runstopped", "state");
  const json& reason = Require(j, "stop_reason", "state");
  if (reason.is_string()) {
    s.stop_reason = reason.get<std::string>();
  } else if (!reason.is_null()) {
    throw std::invalid_argument("state: field 'stop_reason' must be null or a string");
  }
  const json& seq = Require(j, "last_seq", "state");
  if (!seq.is_number_integer()) throw std::invalid_argument("state: field 'last_seq' must be an integer");
  s.last_seq = seq.get<std::int64_t>();
  const json& episode = Require(j, "episode_seq", "state");
  if (!episode.is_number_integer()) throw std::invalid_argument("state: field 'episode_seq' must be an integer");
  s.episode_seq = episode.get<std::int64_t>();
  const json& frames = Require(j, "frames", "state");
  if (!frames.is_number_integer() || frames.get<std::int64_t>() < 0) {
    throw std::invalid_argument("state: field 'frames' must be an integer >= 0");
  }
  s.frames = frames.get<int>();
  return s;
}

}  // namespace whirl::link
