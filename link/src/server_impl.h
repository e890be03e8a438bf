#pragma once
// Private to link/src: the robot server's state, shared by its loop (server.cc) and its request
// handlers (server_requests.cc).

#include <atomic>
#include <chrono>
#include <string>
#include <vector>

#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "whirl/link/protocol.h"
#include "whirl/link/server.h"

namespace whirl::link {
namespace internal {

struct ServerState {
  ServerState(RobotBackend& b, const ServerOptions& o) : backend(b), options(o) {}

  RobotBackend& backend;
  ServerOptions options;
  RobotDescription description;
  zmq::context_t context{1};
  zmq::socket_t router, pub, zap;
  std::vector<std::string> authorized;  // Z85 client keys (CURVE on)
  std::string command_endpoint;
  int state_port = 0;
  SessionGate gate;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  double last_heard_s = 0;   // the open session's last admitted request
  double next_state_s = 0;
  std::int64_t episode_seq = -1;
  bool was_moving = false;

  double Now() const;
  void Log(const std::string& line) const;
  void Bind();
  void SetUpCurve();
  void AnswerZap();
  void Run(const std::atomic<bool>& quit);
  void Tick();
  void Halt(const std::string& reason);
  void PublishState(double now);

  // server_requests.cc
  void ReceiveRequest();
  void Reply(const zmq::message_t& identity, const nlohmann::json& reply,
             const std::vector<const std::string*>& frames = {});
  void Refuse(const zmq::message_t& identity, std::int64_t seq, MessageType type, const Refusal& refusal);
  void Handle(const zmq::message_t& identity, const Request& request);
  nlohmann::json Hello(const Request& request);
  std::optional<Refusal> Execute(const Request& request);
  void Result(const zmq::message_t& identity, const Request& request);
  void Capture(const zmq::message_t& identity, const Request& request);
};

}  // namespace internal

struct RobotServer::Impl : internal::ServerState {
  using ServerState::ServerState;
};

}  // namespace whirl::link
