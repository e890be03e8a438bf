#pragma once
/// @file The robot side of the Stretch link (docs/robot-link.md, "The robot side"): a ZeroMQ
/// ROUTER for requests and a PUB for the state stream, in front of a RobotBackend — the simulated
/// Stretch (sim/served_stretch.h, `whirl sim serve`) here; the bridge on a real Stretch speaks
/// the same protocol with stretch_body behind it. The server enforces every rule of the robot
/// side whatever the learner sends: the refusals of link/protocol.h, one reply per request, the
/// silence watchdog, `stop`, the runstop, homing, and who may command (CURVE keys).

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "whirl/link/protocol.h"

namespace whirl::link {

/// An episode as the robot recorded it: what the `result` reply carries.
struct EpisodeRecord {
  std::int64_t execute_seq = -1;
  bool stopped = false;      // a guarded stop, the watchdog, `stop`, the runstop
  std::string stop_reason;
  /// Per frame: the robot's clock since the episode's start, the joints (the description's
  /// order), the colour image (PNG) and the aligned depth (16-bit PNG, mm; may be empty).
  std::vector<double> t_s;
  std::vector<std::vector<double>> q;
  std::vector<std::string> colour_png;
  std::vector<std::string> depth_png;
  /// Fields a particular robot adds (the simulator's "sim": {"success": ...}); a real robot none.
  nlohmann::json extra = nlohmann::json::object();
};

/// One colour + depth frame now (`capture`).
struct CaptureRecord {
  std::vector<double> q;
  std::string colour_png;
  std::string depth_png;
  /// Fields a particular robot adds (the simulator's "sim": {"demo_frame": ...}); a real robot none.
  nlohmann::json extra = nlohmann::json::object();
};

/// The robot under the server. Called from the server's thread only, except where it says.
class RobotBackend {
 public:
  virtual ~RobotBackend() = default;
  /// Joints (the gripper among them) with limits and maximum speeds, and the camera.
  virtual RobotDescription Describe() const = 0;
  /// Extra fields of the hello reply (the simulator names its task); a real robot none.
  virtual nlohmann::json HelloExtra() const { return nlohmann::json::object(); }
  /// The joints now, in Describe()'s order.
  virtual std::vector<double> Joints() = 0;
  virtual bool Homed() = 0;
  virtual bool Runstopped() = 0;
  /// A robot's own checks of an execute the server's rules passed (its optional fields); a
  /// refusal here is sent as the reply. Default: none.
  virtual std::optional<Refusal> Accept(const JointTrajectory& trajectory, const nlohmann::json& request) {
    (void)trajectory;
    (void)request;
    return std::nullopt;
  }
  /// Starts a trajectory the server checked (limits, speeds, start); `request` is the execute's
  /// header, with any robot-specific optional fields. `execute_seq` names the episode.
  virtual void Begin(const JointTrajectory& trajectory, const nlohmann::json& request,
                     std::int64_t execute_seq) = 0;
  /// Called every loop turn (about 5 ms) with the robot's clock.
  virtual void Advance(double now_s) = 0;
  virtual bool Moving() = 0;
  /// Stops every joint where it is now; the episode ends stopped with `reason`.
  virtual void Halt(const std::string& reason) = 0;
  /// The current episode with the frames recorded so far, or the last finished one (nullptr
  /// before the first).
  virtual const EpisodeRecord* LastEpisode() = 0;
  virtual CaptureRecord Capture() = 0;
};

struct ServerOptions {
  /// The command endpoint; port 0 picks a free one (ServerEndpoints says which).
  std::string bind = "tcp://127.0.0.1:4710";
  /// The state stream's port on the same host (0: a free one).
  int state_port = kDefaultStatePort;
  /// A folder of `whirl link keygen` keys: robot.key_secret and authorized_clients/*.key. Empty:
  /// no CURVE, and the bind must be a loopback address.
  std::filesystem::path keys;
  double watchdog_s = kWatchdogS;
  double state_period_s = kStatePeriodS;
  /// How far an execute's first point may be from the robot's joints (m for prismatic, rad for
  /// revolute joints; the gripper is not checked).
  double start_tolerance = 0.02;
  /// Receives a line per event a person at the robot should see (sessions, refusals, stops, who
  /// was refused access). May be empty.
  std::function<void(const std::string&)> log;
};

class RobotServer {
 public:
  /// Binds both sockets; throws std::runtime_error naming the endpoint (or the keys' file) at fault.
  RobotServer(RobotBackend& backend, const ServerOptions& options);
  ~RobotServer();
  RobotServer(const RobotServer&) = delete;
  RobotServer& operator=(const RobotServer&) = delete;

  /// Serves until `quit` is set (by a signal handler or another thread), then halts a moving
  /// robot ("server shutting down") and returns.
  void Run(const std::atomic<bool>& quit);

  /// The bound endpoints: the command endpoint and the state stream's port.
  const std::string& command_endpoint() const;
  int state_port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Whether `endpoint` (tcp://HOST:PORT) names a loopback address (127.0.0.0/8, ::1, localhost).
bool IsLoopbackEndpoint(const std::string& endpoint);

}  // namespace whirl::link
