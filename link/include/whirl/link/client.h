#pragma once
/// @file The learner's side of the Stretch link (docs/robot-link.md, "The learner's side"):
/// LinkClient speaks the protocol (hello, requests with their one reply, heartbeats from their own
/// thread, the state stream, reconnecting), and LinkRobot is a twin::Robot over it, so the
/// learner executes a ScreenedTrajectory on a real Stretch or on `whirl sim serve` exactly as on
/// the in-process simulator.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "whirl/calibration/camera_model.h"
#include "whirl/link/protocol.h"
#include "whirl/twin/robot.h"
#include "whirl/twin/robot_model.h"

namespace whirl::link {

struct ClientOptions {
  std::string connect = "tcp://127.0.0.1:4710";
  /// A keys folder (link/keys.h): learner.key_secret and robot.key. Empty: no CURVE.
  std::filesystem::path keys;
  /// How long a reply may take (the result's frames get result_timeout_s).
  double reply_timeout_s = 2.0;
  double result_timeout_s = 60.0;
  /// How long to keep trying to reach the robot before an Execute gives up.
  double reconnect_s = 10.0;
  /// No state message for this long while waiting on an episode: the link is lost.
  double state_silence_s = 1.0;
  double heartbeat_period_s = kHeartbeatPeriodS;
  /// A request older than this on arrival is refused as expired (execute, heartbeat).
  double ttl_s = 1.0;
  /// The session's name; empty: learner-<pid>-<random>.
  std::string session;
  std::function<void(const std::string&)> log;
};

/// The link is down or the robot cannot act for a reason outside the sample (a subclass of
/// twin::RobotUnavailable, so the learner records the sample as not executed and stops).
class LinkLost : public twin::RobotUnavailable {
 public:
  using twin::RobotUnavailable::RobotUnavailable;
};

/// A person interrupted the session (LinkRobot::Interrupt, Ctrl-C): the robot was stopped and the
/// episode in flight is not an episode; the learner records the sample as not executed.
class Interrupted : public twin::RobotUnavailable {
 public:
  using twin::RobotUnavailable::RobotUnavailable;
};

struct Reply {
  nlohmann::json header;
  std::vector<std::string> frames;
};

class LinkClient {
 public:
  explicit LinkClient(const ClientOptions& options);
  ~LinkClient();  // says bye when connected, stops the heartbeats
  LinkClient(const LinkClient&) = delete;
  LinkClient& operator=(const LinkClient&) = delete;

  /// Opens a session (again, after a lost link): hello, the clock offset, the state stream.
  /// Keeps trying for options.reconnect_s; throws LinkLost naming the endpoint when it cannot,
  /// std::invalid_argument when the robot's hello reply is malformed.
  void Connect();
  bool connected() const { return connected_.load(); }

  /// One request and its reply (a refusal is a reply: RefusalOf). `t` and `ttl_s` are added on
  /// the robot's clock when `ttl` is set. Throws LinkLost when no reply comes in `timeout_s`.
  Reply Request(MessageType type, nlohmann::json fields = nlohmann::json::object(), double timeout_s = -1,
                bool ttl = false);

  /// Waits on the state stream until `done(state)`; throws LinkLost when the stream is silent
  /// for options.state_silence_s, and returns nullopt after `timeout_s`.
  std::optional<RobotState> WaitForState(const std::function<bool(const RobotState&)>& done, double timeout_s);

  const RobotDescription& robot() const { return robot_; }
  const nlohmann::json& hello() const { return hello_; }
  /// The robot's clock minus ours (s), measured at hello (error: half the round trip).
  double clock_offset_s() const { return clock_offset_s_; }
  const std::string& session() const { return session_; }
  const ClientOptions& options() const { return options_; }

 private:
  void OpenSockets();
  void HeartbeatLoop();
  Reply RequestLocked(MessageType type, nlohmann::json fields, double timeout_s, bool ttl);
  void Log(const std::string& line) const;

  ClientOptions options_;
  std::string session_;
  struct Sockets;
  std::unique_ptr<Sockets> sockets_;
  std::mutex mutex_;  // the command socket and seq
  std::int64_t seq_ = 0;
  RobotDescription robot_;
  nlohmann::json hello_;
  double clock_offset_s_ = 0;
  std::atomic<bool> connected_{false};
  std::atomic<bool> quit_{false};
  std::thread heartbeats_;
};

/// A twin::Robot over the link. Each Execute: reconnect if needed, send the trajectory (with the
/// simulator's optional fields), wait on the state stream for the episode's end, fetch the result
/// with every frame. A refusal of the trajectory (out_of_range, too_fast, bad_start, busy,
/// bad_message) or a stop comes back as a RobotVideo with the robot's reason (no frames for a
/// refusal); the runstop, an unhomed robot and a lost link throw LinkLost.
class LinkRobot : public twin::Robot, public twin::SuccessJudge {
 public:
  /// Connects (throws LinkLost when the robot cannot be reached, std::invalid_argument when its
  /// joints are not the model's). Keeps a reference to `model`.
  LinkRobot(const twin::RobotModel& model, const ClientOptions& options);
  std::string name() const override;
  twin::RobotVideo Execute(const twin::ScreenedTrajectory& trajectory, std::uint64_t episode_seed) override;
  /// The simulator's success label from the last result's optional field; a real robot none.
  std::optional<bool> LastSuccess() const override { return last_success_; }

  /// The camera of the episodes' frames (its hello's episode_camera, else camera).
  const calibration::CameraModel& camera() const { return camera_; }
  /// The camera of `capture`'s frames (its hello's camera): the one a calibration is made with.
  const calibration::CameraModel& capture_camera() const { return capture_camera_; }
  /// The robot's joints now (the model's positions), from the state stream.
  std::optional<Eigen::VectorXd> ReportedPositions() override;
  /// Stops the robot at once (from any thread or a signal handler: it sets a flag the episode's
  /// wait looks at every state message, 40 Hz): an Execute under way sends `stop`, waits for the
  /// robot to stop and throws Interrupted; every later Execute throws Interrupted at once.
  void Interrupt() { interrupted_.store(true); }
  bool interrupted() const { return interrupted_.load(); }
  LinkClient& client() { return client_; }
  const twin::RobotModel& model() const { return model_; }

 private:
  bool Fetch(std::int64_t execute_seq, bool partial, twin::RobotVideo* video);
  const twin::RobotModel& model_;
  LinkClient client_;
  calibration::CameraModel camera_, capture_camera_;
  std::optional<bool> last_success_;
  std::atomic<bool> interrupted_{false};
};

}  // namespace whirl::link
