// The learner's side of the link: sockets, requests and their replies, heartbeats, the state
// stream, reconnecting. LinkRobot (link_robot.cc) is the twin::Robot on top.

#include "whirl/link/client.h"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <random>

#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "whirl/link/keys.h"

namespace whirl::link {

using nlohmann::json;

namespace {

double Clock() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string NewSessionName() {
  std::random_device rd;
  char buf[64];
  std::snprintf(buf, sizeof(buf), "learner-%d-%08x", static_cast<int>(getpid()), rd());
  return buf;
}

// Whether `socket` has a message within `ms`; a signal's interruption counts as none.
bool PollIn(zmq::socket_t& socket, int ms) {
  zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
  try {
    zmq::poll(&item, 1, std::chrono::milliseconds(ms));
  } catch (const zmq::error_t& e) {
    if (e.num() != EINTR) throw;
    return false;
  }
  return (item.revents & ZMQ_POLLIN) != 0;
}

std::string StateEndpoint(const std::string& connect, int port) {
  const std::size_t colon = connect.rfind(':');
  return connect.substr(0, colon) + ":" + std::to_string(port);
}

}  // namespace

struct LinkClient::Sockets {
  zmq::context_t context{1};
  zmq::socket_t dealer, sub;
};

LinkClient::LinkClient(const ClientOptions& options)
    : options_(options), session_(options.session.empty() ? NewSessionName() : options.session),
      sockets_(std::make_unique<Sockets>()) {}

LinkClient::~LinkClient() {
  quit_ = true;
  if (heartbeats_.joinable()) heartbeats_.join();
  if (connected_) {
    try {
      std::lock_guard<std::mutex> lock(mutex_);
      RequestLocked(MessageType::kBye, json::object(), 0.5, false);
    } catch (const std::exception&) {
      // The robot is gone; nothing to say goodbye to.
    }
  }
}

void LinkClient::Log(const std::string& line) const {
  if (options_.log) options_.log(line);
}

void LinkClient::OpenSockets() {
  Sockets& s = *sockets_;
  s.dealer = zmq::socket_t(s.context, zmq::socket_type::dealer);
  s.dealer.set(zmq::sockopt::linger, 0);
  s.dealer.set(zmq::sockopt::immediate, 1);  // nothing queued for a connection that is not up
  s.sub = zmq::socket_t(s.context, zmq::socket_type::sub);
  s.sub.set(zmq::sockopt::linger, 0);
  s.sub.set(zmq::sockopt::subscribe, "");
  if (!options_.keys.empty()) {
    const CurveKeyPair learner = ReadCertificate(options_.keys / "learner.key_secret", true);
    const CurveKeyPair robot = ReadCertificate(options_.keys / "robot.key", false);
    for (zmq::socket_t* socket : {&s.dealer, &s.sub}) {
      socket->set(zmq::sockopt::curve_serverkey, robot.public_z85);
      socket->set(zmq::sockopt::curve_publickey, learner.public_z85);
      socket->set(zmq::sockopt::curve_secretkey, learner.secret_z85);
    }
  }
  try {
    s.dealer.connect(options_.connect);
  } catch (const zmq::error_t& e) {
    throw std::invalid_argument("connect " + options_.connect + ": " + e.what());
  }
}

Reply LinkClient::RequestLocked(MessageType type, json fields, double timeout_s, bool ttl) {
  const std::int64_t seq = ++seq_;
  json header = MakeHeader(session_, seq, type, std::move(fields));
  if (ttl) {
    header["t"] = Clock() + clock_offset_s_;
    header["ttl_s"] = options_.ttl_s;
  }
  const std::string text = header.dump();
  const double deadline = Clock() + (timeout_s > 0 ? timeout_s : options_.reply_timeout_s);
  zmq::socket_t& dealer = sockets_->dealer;
  auto lost = [&](const std::string& what) {
    return LinkLost(std::string(ToString(type)) + " seq " + std::to_string(seq) + " to " + options_.connect + ": " + what);
  };
  // With `immediate`, a send waits until the connection is up.
  for (;;) {
    if (dealer.send(zmq::buffer(text), zmq::send_flags::dontwait)) break;
    if (Clock() > deadline) throw lost("the robot cannot be reached");
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (;;) {
    const double left = deadline - Clock();
    if (left <= 0) throw lost("no reply");
    if (!PollIn(dealer, std::max(1, static_cast<int>(left * 1e3)))) continue;
    std::vector<zmq::message_t> parts;
    if (!zmq::recv_multipart(dealer, std::back_inserter(parts))) continue;
    if (parts.empty()) continue;
    Reply r;
    r.header = json::parse(parts[0].to_string_view(), nullptr, false);
    if (r.header.is_discarded() || !r.header.is_object() || !r.header.contains("seq") ||
        !r.header["seq"].is_number_integer()) {
      throw lost("a reply that is not a JSON header with a seq");
    }
    if (r.header["seq"].get<std::int64_t>() != seq) continue;  // a late reply to an earlier request
    for (std::size_t i = 1; i < parts.size(); ++i) r.frames.push_back(parts[i].to_string());
    return r;
  }
}

Reply LinkClient::Request(MessageType type, json fields, double timeout_s, bool ttl) {
  std::lock_guard<std::mutex> lock(mutex_);
  Reply r = RequestLocked(type, std::move(fields), timeout_s, ttl);
  if (const auto refusal = RefusalOf(r.header); refusal && refusal->code == ErrorCode::kNoSession) {
    connected_ = false;  // the robot side restarted or another session took over
  }
  return r;
}

void LinkClient::Connect() {
  const double deadline = Clock() + options_.reconnect_s;
  for (int attempt = 0;; ++attempt) {
    try {
      std::lock_guard<std::mutex> lock(mutex_);
      connected_ = false;
      OpenSockets();
      const double sent = Clock();
      const Reply r = RequestLocked(MessageType::kHello, json::object(),
                                    std::min(options_.reply_timeout_s, std::max(0.2, deadline - Clock())), false);
      const double received = Clock();
      if (const auto refusal = RefusalOf(r.header)) {
        throw std::invalid_argument("hello to " + options_.connect + " refused: " + ToString(refusal->code) + ": " +
                                    refusal->message);
      }
      hello_ = r.header;
      robot_ = RobotDescriptionFromJson(hello_.at("robot"));
      if (!hello_.contains("t") || !hello_["t"].is_number() || !hello_.contains("state_port") ||
          !hello_["state_port"].is_number_integer()) {
        throw std::invalid_argument("hello reply from " + options_.connect + ": needs numbers 't' and 'state_port'");
      }
      clock_offset_s_ = hello_["t"].get<double>() - 0.5 * (sent + received);
      sockets_->sub.connect(StateEndpoint(options_.connect, hello_["state_port"].get<int>()));
      connected_ = true;
      break;
    } catch (const LinkLost& e) {
      if (Clock() > deadline) throw LinkLost("cannot reach the robot at " + options_.connect + " for " +
                                             std::to_string(static_cast<int>(std::lround(options_.reconnect_s))) + " s: " + e.what());
      if (attempt == 0) Log("waiting for the robot at " + options_.connect + " ...");
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
  Log("session '" + session_ + "' open with " + robot_.name + " at " + options_.connect);
  if (!heartbeats_.joinable()) heartbeats_ = std::thread([this] { HeartbeatLoop(); });
}

// Heartbeats from their own thread while connected; when the command socket is busy with a
// request, that request is the traffic the robot's watchdog sees, and the beat is skipped.
void LinkClient::HeartbeatLoop() {
  double next = Clock();
  while (!quit_) {
    next += options_.heartbeat_period_s;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::max(0.0, next - Clock())));
    if (!connected_ || quit_) continue;
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) continue;
    try {
      const Reply r = RequestLocked(MessageType::kHeartbeat, json::object(), 0.5, true);
      if (const auto refusal = RefusalOf(r.header); refusal && refusal->code == ErrorCode::kNoSession) {
        connected_ = false;
        Log("the robot no longer knows session '" + session_ + "' (" + refusal->message + ")");
      }
    } catch (const LinkLost& e) {
      connected_ = false;
      Log(std::string("heartbeat: ") + e.what());
    }
  }
}

std::optional<RobotState> LinkClient::WaitForState(const std::function<bool(const RobotState&)>& done,
                                                   double timeout_s) {
  const double start = Clock();
  double last_heard = start;
  zmq::socket_t& sub = sockets_->sub;
  for (;;) {
    const double now = Clock();
    if (!connected_) throw LinkLost("the link to " + options_.connect + " was lost while waiting on the robot");
    if (now - last_heard > options_.state_silence_s) {
      throw LinkLost("no state from " + options_.connect + " for " + std::to_string(now - last_heard) + " s");
    }
    if (now - start > timeout_s) return std::nullopt;
    if (!PollIn(sub, 20)) continue;
    zmq::message_t m;
    if (!sub.recv(m, zmq::recv_flags::dontwait)) continue;
    last_heard = Clock();
    const json j = json::parse(m.to_string_view(), nullptr, false);
    RobotState s;
    try {
      s = RobotStateFromJson(j);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error("a malformed state message from " + options_.connect + ": " + e.what());
    }
    if (done(s)) return s;
  }
}

}  // namespace whirl::link
