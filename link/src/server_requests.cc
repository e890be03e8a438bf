// What the robot side does with each request (docs/robot-link.md, "Requests"): read it within
// the size limits, admit it through the session gate, act, and send exactly one reply.

#include <cmath>
#include <cstdio>

#include "server_impl.h"

namespace whirl::link::internal {
namespace {

using nlohmann::json;

// A request's frames in memory at most: the header's limit, and the binary frames' limits; what
// is above is read and dropped, never kept.
constexpr std::size_t kMaxRequestBytes = kMaxHeaderBytes + (std::size_t{256} << 20);

// The seq of a header the parser refused, when it can be read at all (-1 otherwise), so the
// refusal still names the request it answers.
std::int64_t SeqOf(std::string_view header) {
  if (header.size() > kMaxHeaderBytes) return -1;
  const json j = json::parse(header.begin(), header.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("seq") || !j["seq"].is_number_integer()) return -1;
  return j["seq"].get<std::int64_t>();
}

}  // namespace

void ServerState::ReceiveRequest() {
  std::vector<zmq::message_t> parts;
  std::size_t bytes = 0;
  bool dropped = false;
  for (;;) {
    zmq::message_t m;
    if (!router.recv(m, zmq::recv_flags::dontwait)) break;
    const bool more = m.more();
    bytes += m.size();
    if (parts.size() > static_cast<std::size_t>(kMaxFrames) + 1 || bytes > kMaxRequestBytes) {
      dropped = true;
    } else {
      parts.push_back(std::move(m));
    }
    if (!more) break;
  }
  if (parts.empty()) return;
  const zmq::message_t& identity = parts[0];
  if (dropped || parts.size() < 2) {
    Refuse(identity, -1, MessageType::kHeartbeat,
           Refusal{ErrorCode::kBadMessage, dropped ? "message too large (frames or bytes)" : "empty message"});
    return;
  }
  std::vector<std::string_view> views;
  for (std::size_t i = 1; i < parts.size(); ++i) views.emplace_back(parts[i].data<char>(), parts[i].size());
  Request request;
  if (auto r = ParseRequest(views, &request)) {
    Refuse(identity, SeqOf(views[0]), MessageType::kHeartbeat, *r);
    return;
  }
  const std::string previous = gate.open() ? gate.session() : "";
  if (auto r = gate.Admit(request.header, Now())) {
    Refuse(identity, request.header.seq, request.header.type, *r);
    return;
  }
  if (gate.session() != previous) {
    if (backend.Moving()) Halt("a new session '" + gate.session() + "' opened while '" + previous + "' was moving");
    episode_seq = -1;
    Log("session '" + gate.session() + "' opened");
  }
  last_heard_s = Now();
  Handle(identity, request);
}

void ServerState::Reply(const zmq::message_t& identity, const json& reply, const std::vector<const std::string*>& frames) {
  json header = reply;
  if (!frames.empty()) header["frames"] = frames.size();
  const std::string text = header.dump();
  router.send(zmq::buffer(identity.data(), identity.size()), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
  router.send(zmq::buffer(text), frames.empty() ? zmq::send_flags::dontwait
                                                : zmq::send_flags::sndmore | zmq::send_flags::dontwait);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    router.send(zmq::buffer(*frames[i]), i + 1 < frames.size() ? zmq::send_flags::sndmore | zmq::send_flags::dontwait
                                                               : zmq::send_flags::dontwait);
  }
}

void ServerState::Refuse(const zmq::message_t& identity, std::int64_t seq, MessageType type, const Refusal& refusal) {
  Log("refused seq " + std::to_string(seq) + (seq >= 0 ? std::string(" (") + ToString(type) + ")" : "") + ": " +
      ToString(refusal.code) + ": " + refusal.message);
  Reply(identity, ReplyRefused(seq, refusal));
}

void ServerState::Handle(const zmq::message_t& identity, const Request& request) {
  const Header& h = request.header;
  switch (h.type) {
    case MessageType::kHello:
      Reply(identity, ReplyOk(h.seq, Hello(request)));
      return;
    case MessageType::kHeartbeat:
      Reply(identity, ReplyOk(h.seq, {{"t", Now()}}));
      return;
    case MessageType::kExecute:
      if (auto r = Execute(request)) {
        Refuse(identity, h.seq, h.type, *r);
      } else {
        Reply(identity, ReplyOk(h.seq, {{"accepted", true}}));
      }
      return;
    case MessageType::kResult:
      Result(identity, request);
      return;
    case MessageType::kCapture:
      Capture(identity, request);
      return;
    case MessageType::kStop: {
      const bool moving = backend.Moving();
      if (moving) Halt("stop: requested by session '" + gate.session() + "'");
      Reply(identity, ReplyOk(h.seq, {{"was_moving", moving}}));
      return;
    }
    case MessageType::kBye:
      if (backend.Moving()) Halt("bye: session '" + gate.session() + "' closed while moving");
      Log("session '" + gate.session() + "' closed");
      gate.Close();
      Reply(identity, ReplyOk(h.seq));
      return;
  }
}

json ServerState::Hello(const Request&) {
  json j = {{"robot", ToJson(description)},
            {"camera", description.camera},
            {"episode_camera", description.episode_camera.is_null() ? description.camera : description.episode_camera},
            {"homed", backend.Homed()},
            {"runstopped", backend.Runstopped()},
            {"state_port", state_port},
            {"t", Now()}};
  const json extra = backend.HelloExtra();
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

std::optional<Refusal> ServerState::Execute(const Request& request) {
  if (!backend.Homed()) return Refusal{ErrorCode::kNotHomed, "the robot is not homed: home it on the robot first"};
  if (backend.Runstopped()) {
    return Refusal{ErrorCode::kRunstopped, "the runstop is pressed: release it on the robot (never over the link)"};
  }
  if (backend.Moving()) {
    return Refusal{ErrorCode::kBusy, "episode " + std::to_string(episode_seq) + " is still running"};
  }
  const json& fields = request.header.fields;
  if (!fields.contains("trajectory")) return Refusal{ErrorCode::kBadMessage, "trajectory: missing"};
  JointTrajectory trajectory;
  if (auto r = ParseTrajectory(fields["trajectory"], description, &trajectory)) return r;
  // The first point must be where the robot is: the robot never jumps to a start it was not at.
  const std::vector<double> q = backend.Joints();
  for (std::size_t k = 0; k < trajectory.joints.size(); ++k) {
    const std::string& name = trajectory.joints[k];
    if (name == kGripperJoint) continue;
    std::size_t i = 0;
    while (i < description.joints.size() && description.joints[i].name != name) ++i;
    const double off = trajectory.points[0].q[k] - q.at(i);
    if (std::abs(off) > options.start_tolerance) {
      char buf[200];
      std::snprintf(buf, sizeof(buf), "points[0] %s: %.6g, but the robot is at %.6g (tolerance %.3g)", name.c_str(),
                    trajectory.points[0].q[k], q[i], options.start_tolerance);
      return Refusal{ErrorCode::kBadStart, buf};
    }
  }
  if (auto r = backend.Accept(trajectory, fields)) return r;
  backend.Begin(trajectory, fields, request.header.seq);
  episode_seq = request.header.seq;
  last_heard_s = Now();
  char buf[160];
  std::snprintf(buf, sizeof(buf), "episode %lld: %zu points, %.1f s", static_cast<long long>(episode_seq),
                trajectory.points.size(), trajectory.points.back().t_s);
  Log(buf);
  return std::nullopt;
}

// The episode's frames from `from_frame` on: those recorded so far while it runs (with
// "partial": true; without it a running episode is busy), all that remain once it has ended.
void ServerState::Result(const zmq::message_t& identity, const Request& request) {
  const Header& h = request.header;
  const json& f = h.fields;
  const bool partial = f.contains("partial") && f["partial"].is_boolean() && f["partial"].get<bool>();
  const bool moving = backend.Moving();
  if (moving && !partial) {
    Refuse(identity, h.seq, h.type, {ErrorCode::kBusy, "episode " + std::to_string(episode_seq) + " is still running"});
    return;
  }
  const EpisodeRecord* e = backend.LastEpisode();
  const std::int64_t want = f.contains("execute_seq") && f["execute_seq"].is_number_integer()
                                ? f["execute_seq"].get<std::int64_t>()
                                : episode_seq;
  if (e == nullptr || episode_seq < 0 || e->execute_seq != want) {
    Refuse(identity, h.seq, h.type,
           {ErrorCode::kBadMessage, "no episode with execute_seq " + std::to_string(want) + " in this session"});
    return;
  }
  const std::size_t n = e->t_s.size();
  std::size_t from = 0;
  if (f.contains("from_frame")) {
    if (!f["from_frame"].is_number_unsigned() || f["from_frame"].get<std::uint64_t>() > n) {
      Refuse(identity, h.seq, h.type,
             {ErrorCode::kBadMessage, "from_frame: must be a whole number in 0.." + std::to_string(n)});
      return;
    }
    from = f["from_frame"].get<std::size_t>();
  }
  std::vector<std::string> names;
  for (const JointLimits& j : description.joints) names.push_back(j.name);
  json reply = ReplyOk(h.seq, {{"execute_seq", e->execute_seq},
                               {"complete", !moving},
                               {"from_frame", from},
                               {"joints", names},
                               {"t", std::vector<double>(e->t_s.begin() + from, e->t_s.end())},
                               {"q", std::vector<std::vector<double>>(e->q.begin() + from, e->q.end())},
                               {"frame_layout", "colour_png,depth_png per frame"}});
  if (!moving) {
    reply["stopped"] = e->stopped;
    reply["stop_reason"] = e->stopped ? json(e->stop_reason) : json(nullptr);
    for (auto it = e->extra.begin(); it != e->extra.end(); ++it) reply[it.key()] = it.value();
  }
  std::vector<const std::string*> frames;
  static const std::string kNoDepth;
  for (std::size_t i = from; i < n; ++i) {
    frames.push_back(&e->colour_png[i]);
    frames.push_back(i < e->depth_png.size() ? &e->depth_png[i] : &kNoDepth);
  }
  Reply(identity, reply, frames);
}

void ServerState::Capture(const zmq::message_t& identity, const Request& request) {
  const CaptureRecord c = backend.Capture();
  std::vector<std::string> names;
  for (const JointLimits& j : description.joints) names.push_back(j.name);
  json reply = ReplyOk(request.header.seq, {{"joints", names}, {"q", c.q}, {"t", Now()},
                                            {"frame_layout", "colour_png,depth_png"}});
  for (auto it = c.extra.begin(); it != c.extra.end(); ++it) reply[it.key()] = it.value();
  Reply(identity, reply, {&c.colour_png, &c.depth_png});
}

}  // namespace whirl::link::internal
