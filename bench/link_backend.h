#pragma once
// The robot side the link benchmarks talk to: a link::RobotBackend whose episode takes a set wall
// time and returns the same encoded frames `frames` times, and a server over it in a thread
// (bench_link, fuzz_link).

#include <algorithm>
#include <atomic>
#include <optional>
#include <thread>
#include <string>
#include <vector>

#include "whirl/link/server.h"

namespace whirl::bench {

// A robot whose episode takes `motion_s` of wall time, with `frames` frames captured evenly over it.
class TimedBackend : public link::RobotBackend {
 public:
  TimedBackend(link::RobotDescription d, std::vector<double> q, std::string colour, std::string depth, int frames,
               double motion_s)
      : d_(std::move(d)), q_(std::move(q)), colour_(std::move(colour)), depth_(std::move(depth)), frames_(frames),
        motion_s_(motion_s) {}
  link::RobotDescription Describe() const override { return d_; }
  std::vector<double> Joints() override { return q_; }
  bool Homed() override { return true; }
  bool Runstopped() override { return false; }
  void Begin(const link::JointTrajectory&, const nlohmann::json&, std::int64_t seq) override {
    episode_ = {};
    episode_.execute_seq = seq;
    begin_s_ = -1;
    moving_ = true;
  }
  void Advance(double now_s) override {
    if (!moving_) return;
    if (begin_s_ < 0) begin_s_ = now_s;
    Record(now_s - begin_s_);
    if (now_s - begin_s_ >= motion_s_) Finish(std::nullopt);
  }
  bool Moving() override { return moving_; }
  void Halt(const std::string& reason) override { Finish(reason); }
  const link::EpisodeRecord* LastEpisode() override { return &episode_; }
  link::CaptureRecord Capture() override { return {q_, colour_, depth_}; }

 private:
  // The frames a camera has taken `elapsed_s` into the motion (evenly over it).
  void Record(double elapsed_s) {
    for (int i = static_cast<int>(episode_.t_s.size()); i < frames_; ++i) {
      const double t = motion_s_ * i / std::max(1, frames_ - 1);
      if (t > elapsed_s) break;
      episode_.t_s.push_back(t);
      episode_.q.push_back(q_);
      episode_.colour_png.push_back(colour_);
      episode_.depth_png.push_back(depth_);
    }
  }
  void Finish(const std::optional<std::string>& reason) {
    if (!reason) Record(motion_s_);
    episode_.stopped = reason.has_value();
    episode_.stop_reason = reason.value_or("");
    moving_ = false;
  }
  link::RobotDescription d_;
  std::vector<double> q_;
  std::string colour_, depth_;
  int frames_;
  double motion_s_;
  bool moving_ = false;
  double begin_s_ = -1;
  link::EpisodeRecord episode_;
};

/// A RobotServer over `backend` on free loopback ports, serving from its own thread until destroyed.
class ServerThread {
 public:
  explicit ServerThread(link::RobotBackend& backend) : server_(backend, LoopbackOptions()), thread_([this] { server_.Run(quit_); }) {}
  ~ServerThread() {
    quit_ = true;
    thread_.join();
  }
  const std::string& endpoint() const { return server_.command_endpoint(); }

 private:
  static link::ServerOptions LoopbackOptions() {
    link::ServerOptions o;
    o.bind = "tcp://127.0.0.1:0";
    o.state_port = 0;
    return o;
  }
  std::atomic<bool> quit_{false};
  link::RobotServer server_;
  std::thread thread_;
};

}  // namespace whirl::bench
