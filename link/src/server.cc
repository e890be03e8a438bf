// The robot side's loop: sockets, the watchdog, the runstop and the state stream. What each
// request does is in server_requests.cc.

#include "whirl/link/server.h"

#include <cerrno>
#include <algorithm>
#include <chrono>
#include <regex>
#include <stdexcept>

#include "server_impl.h"
#include "whirl/link/keys.h"

namespace whirl::link {

bool IsLoopbackEndpoint(const std::string& endpoint) {
  static const std::regex re(R"(^tcp://(\[?[^\]]*\]?):([0-9]+|\*)$)");
  std::smatch m;
  if (!std::regex_match(endpoint, m, re)) return false;
  const std::string host = m[1].str();
  return host == "localhost" || host == "[::1]" || host == "::1" || host.rfind("127.", 0) == 0;
}

namespace internal {
namespace {

// tcp://HOST:PORT with port 0 meaning "any free one" (ZeroMQ's `*`).
std::string ZmqEndpoint(const std::string& endpoint) {
  static const std::regex re(R"(^(tcp://.+):0$)");
  std::smatch m;
  return std::regex_match(endpoint, m, re) ? m[1].str() + ":*" : endpoint;
}

std::string HostOf(const std::string& endpoint) {
  const std::size_t colon = endpoint.rfind(':');
  if (endpoint.rfind("tcp://", 0) != 0 || colon == std::string::npos || colon < 6) {
    throw std::runtime_error("bind " + endpoint + ": not tcp://HOST:PORT");
  }
  return endpoint.substr(0, colon);
}

int PortOf(const std::string& endpoint) { return std::stoi(endpoint.substr(endpoint.rfind(':') + 1)); }

}  // namespace

double ServerState::Now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void ServerState::Log(const std::string& line) const {
  if (options.log) options.log(line);
}

void ServerState::SetUpCurve() {
  if (options.keys.empty()) {
    if (!IsLoopbackEndpoint(options.bind)) {
      throw std::runtime_error("bind " + options.bind +
                               ": without keys the robot binds to loopback only (127.0.0.1); give keys "
                               "(`whirl link keygen`) to accept clients from the network");
    }
    Log("no keys: accepting any client on loopback only (" + options.bind + ")");
    return;
  }
  const CurveKeyPair robot = ReadCertificate(options.keys / "robot.key_secret", true);
  authorized = ReadAuthorizedKeys(options.keys / "authorized_clients");
  zap = zmq::socket_t(context, zmq::socket_type::rep);
  zap.bind("inproc://zeromq.zap.01");
  for (zmq::socket_t* s : {&router, &pub}) {
    s->set(zmq::sockopt::curve_server, 1);
    s->set(zmq::sockopt::curve_secretkey, robot.secret_z85);
    s->set(zmq::sockopt::zap_domain, "whirl");
  }
  Log("CURVE on: " + std::to_string(authorized.size()) + " client key(s) from " +
      (options.keys / "authorized_clients").string());
}

// One ZAP request (RFC 27): accept a CURVE client whose key is listed, log any other.
void ServerState::AnswerZap() {
  std::vector<zmq::message_t> parts;
  if (!zmq::recv_multipart(zap, std::back_inserter(parts), zmq::recv_flags::dontwait)) return;
  if (parts.size() < 6) return;
  const std::string version = parts[0].to_string(), id = parts[1].to_string(), address = parts[3].to_string();
  const std::string mechanism = parts[5].to_string();
  std::string client = "(no key)";
  bool ok = false;
  if (mechanism == "CURVE" && parts.size() >= 7 && parts[6].size() == 32) {
    char z85[41];
    zmq_z85_encode(z85, static_cast<const std::uint8_t*>(parts[6].data()), 32);
    client = z85;
    ok = std::find(authorized.begin(), authorized.end(), client) != authorized.end();
  }
  if (!ok) Log("refused access: client key " + client + " from " + address + " (" + mechanism + ") is not listed");
  const std::string code = ok ? "200" : "400", text = ok ? "OK" : "client key not authorized";
  std::array<zmq::const_buffer, 6> reply = {zmq::buffer(version), zmq::buffer(id), zmq::buffer(code),
                                            zmq::buffer(text), zmq::buffer(std::string_view(ok ? client : "")),
                                            zmq::buffer(std::string_view(""))};
  zmq::send_multipart(zap, reply);
}

void ServerState::Bind() {
  router = zmq::socket_t(context, zmq::socket_type::router);
  pub = zmq::socket_t(context, zmq::socket_type::pub);
  for (zmq::socket_t* s : {&router, &pub}) s->set(zmq::sockopt::linger, 0);
  // A frame above the limit closes its connection while ZeroMQ reads its size: never allocated.
  router.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(kMaxFrameBytes));
  router.set(zmq::sockopt::router_mandatory, 0);
  SetUpCurve();
  try {
    router.bind(ZmqEndpoint(options.bind));
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("bind " + options.bind + ": " + e.what());
  }
  command_endpoint = router.get(zmq::sockopt::last_endpoint);
  const std::string state = HostOf(command_endpoint) + ":" +
                            (options.state_port == 0 ? std::string("*") : std::to_string(options.state_port));
  try {
    pub.bind(state);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("bind " + state + " (the state stream): " + e.what());
  }
  state_port = PortOf(pub.get(zmq::sockopt::last_endpoint));
}

// Every loop turn: the robot moves on, the watchdog and the runstop act, the state goes out.
void ServerState::Tick() {
  const double now = Now();
  backend.Advance(now);
  if (backend.Moving()) {
    if (backend.Runstopped()) {
      Halt("runstop");
    } else if (now - last_heard_s > options.watchdog_s) {
      char buf[160];
      std::snprintf(buf, sizeof(buf), "watchdog: session '%s' silent for %.3f s while moving",
                    gate.session().c_str(), now - last_heard_s);
      Halt(buf);
    }
  }
  // Every state_period_s, and at once when the robot stops (the learner waits on that).
  const bool moving = backend.Moving();
  const bool stopped = was_moving && !moving;
  was_moving = moving;
  if (now >= next_state_s || stopped) {
    PublishState(now);
    // On a fixed schedule (no drift from the loop's turns); after a pause, from now.
    next_state_s = std::max(next_state_s + options.state_period_s, now);
  }
}

void ServerState::Halt(const std::string& reason) {
  backend.Halt(reason);
  Log("stopped: " + reason);
}

void ServerState::PublishState(double now) {
  RobotState s;
  s.t_s = now;
  const std::vector<double> q = backend.Joints();
  for (std::size_t i = 0; i < q.size() && i < description.joints.size(); ++i) s.joints[description.joints[i].name] = q[i];
  s.moving = backend.Moving();
  s.homed = backend.Homed();
  s.runstopped = backend.Runstopped();
  if (const EpisodeRecord* e = backend.LastEpisode(); e != nullptr && e->execute_seq == episode_seq) {
    if (!s.moving && e->stopped) s.stop_reason = e->stop_reason;
    s.frames = static_cast<int>(e->t_s.size());
  }
  s.last_seq = gate.last_seq();
  s.episode_seq = episode_seq;
  const std::string text = ToJson(s).dump();
  pub.send(zmq::buffer(text), zmq::send_flags::dontwait);
}

void ServerState::Run(const std::atomic<bool>& quit) {
  std::vector<zmq::pollitem_t> items = {{router.handle(), 0, ZMQ_POLLIN, 0}};
  if (zap) items.push_back({zap.handle(), 0, ZMQ_POLLIN, 0});
  while (!quit.load()) {
    try {
      zmq::poll(items.data(), items.size(), std::chrono::milliseconds(5));
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR) throw;
      continue;  // a signal (SIGTERM, the runstop's SIGUSR1): the loop looks at it
    }
    if (items.size() > 1 && (items[1].revents & ZMQ_POLLIN)) AnswerZap();
    if (items[0].revents & ZMQ_POLLIN) ReceiveRequest();
    Tick();
  }
  if (backend.Moving()) Halt("the server is shutting down");
  PublishState(Now());
}

}  // namespace internal

RobotServer::RobotServer(RobotBackend& backend, const ServerOptions& options)
    : impl_(std::make_unique<Impl>(backend, options)) {
  impl_->description = backend.Describe();
  impl_->Bind();
}

RobotServer::~RobotServer() = default;

void RobotServer::Run(const std::atomic<bool>& quit) { impl_->Run(quit); }
const std::string& RobotServer::command_endpoint() const { return impl_->command_endpoint; }
int RobotServer::state_port() const { return impl_->state_port; }

}  // namespace whirl::link
