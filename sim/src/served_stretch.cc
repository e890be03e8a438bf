#include "whirl/sim/served_stretch.h"

#include <algorithm>
#include <stdexcept>

#include "whirl/link/twin_wire.h"

namespace whirl::sim {

using nlohmann::json;

// An episode the worker simulated: the video, the truth at each frame, the encoded frames.
struct ServedStretch::Simulated {
  twin::Trajectory trajectory;
  std::uint64_t seed = 0;
  std::atomic<bool> done{false};
  twin::RobotVideo video;
  std::vector<double> object_q;
  std::vector<bool> gripper_closed;
  bool success = false;
  std::vector<std::string> colour_png, depth_png;
  std::string error;
  Eigen::VectorXd kitchen_start;  // manual resets: the kitchen as the last episode left it
  Eigen::VectorXd kitchen_end;
};

namespace {
const ServedStretchOptions& CheckedServed(const ServedStretchOptions& o) {
  if (!(o.time_scale > 0)) throw std::invalid_argument("ServedStretchOptions: time_scale must be > 0");
  return o;
}
}  // namespace

ServedStretch::ServedStretch(const Task& task, const twin::RobotModel& robot, const ServedStretchOptions& options)
    : task_(task),
      robot_(robot),
      options_(CheckedServed(options)),
      sim_(task, robot, options.robot),
      description_(link::DescribeModel(robot, link::CameraInfoJson(task.camera))),
      q_start_(StartPositions(task, robot)),
      homed_(options.homed),
      q_now_(q_start_),
      kitchen_now_(KitchenPositions(task, task.object_start)) {
  description_.name = "simulated Stretch (" + robot.name() + ") in " + task.name;
  description_.episode_camera = link::CameraInfoJson(sim_.camera());
}

ServedStretch::~ServedStretch() {
  if (worker_.joinable()) worker_.join();
}

link::RobotDescription ServedStretch::Describe() const { return description_; }

json ServedStretch::HelloExtra() const {
  return {{"sim", {{"task", task_.name}, {"time_scale", options_.time_scale}}}};
}

double ServedStretch::Played(double now_s) const {
  return ready_s_ < 0 ? -1.0 : (now_s - ready_s_) * options_.time_scale;
}

// The model's positions now (along the episode as it plays) and, when asked, whether the gripper
// is closed.
Eigen::VectorXd ServedStretch::PositionsNow(bool* gripper_closed) const {
  bool ignored = false;
  if (gripper_closed == nullptr) gripper_closed = &ignored;
  *gripper_closed = false;
  if (!moving_ || ready_s_ < 0) return q_now_;
  const twin::RobotVideo& v = simulated_->video;
  const double t = Played(now_s_);
  std::size_t i = 0;
  while (i + 1 < v.t_s.size() && v.t_s[i + 1] <= t) ++i;
  if (i + 1 >= v.t_s.size()) {
    *gripper_closed = simulated_->gripper_closed.back();
    return v.q_robot.back();
  }
  const double f = std::clamp((t - v.t_s[i]) / (v.t_s[i + 1] - v.t_s[i]), 0.0, 1.0);
  *gripper_closed = simulated_->gripper_closed[i];
  return v.q_robot[i] + f * (v.q_robot[i + 1] - v.q_robot[i]);
}

std::vector<double> ServedStretch::Joints() {
  bool closed = false;
  const Eigen::VectorXd q = PositionsNow(&closed);
  return link::WirePositions(robot_, q, closed);
}

std::optional<link::Refusal> ServedStretch::Accept(const link::JointTrajectory& trajectory, const json& request) {
  auto next = std::make_shared<Simulated>();
  const json sim = request.value("sim", json::object());
  try {
    next->trajectory = link::FromWire(robot_, trajectory, sim, q_now_);
  } catch (const std::invalid_argument& e) {
    return link::Refusal{link::ErrorCode::kBadMessage, e.what()};
  }
  if (sim.is_object() && sim.contains("episode_seed")) {
    if (!sim["episode_seed"].is_number_unsigned()) {
      return link::Refusal{link::ErrorCode::kBadMessage, "sim.episode_seed: must be a whole number >= 0"};
    }
    next->seed = sim["episode_seed"].get<std::uint64_t>();
  }
  accepted_ = std::move(next);
  return std::nullopt;
}

void ServedStretch::Begin(const link::JointTrajectory&, const json&, std::int64_t execute_seq) {
  if (worker_.joinable()) worker_.join();  // a halted episode's simulation still running
  simulated_ = std::move(accepted_);
  moving_ = true;
  ready_s_ = -1;
  episode_ = link::EpisodeRecord{};
  episode_.execute_seq = execute_seq;
  demo_start_s_ = -1;  // the person stepped away when the robot moved
  std::shared_ptr<Simulated> s = simulated_;
  s->kitchen_start = kitchen_now_;
  worker_ = std::thread([this, s, manual = options_.manual_resets] {
    try {
      s->video = sim_.Play(s->trajectory, s->seed, manual ? &s->kitchen_start : nullptr);
      s->object_q = sim_.last_object_positions();
      s->gripper_closed = sim_.last_gripper_closed();
      s->success = sim_.LastSuccess().value_or(false);
      for (std::size_t i = 0; i < s->video.colour.size(); ++i) {
        s->colour_png.push_back(link::EncodePng(s->video.colour[i]));
        s->depth_png.push_back(link::EncodePng(s->video.depth[i]));
      }
    } catch (const std::exception& e) {
      s->error = e.what();
    }
    s->done.store(true, std::memory_order_release);
  });
}

void ServedStretch::Advance(double now_s) {
  now_s_ = now_s;
  if (!moving_ && reset_requested_.exchange(false)) kitchen_now_ = KitchenPositions(task_, task_.object_start);
  if (demo_requested_.exchange(false) && !moving_) {
    if (!demo_) demo_ = std::make_unique<SimulatedHumanDemo>(task_, options_.demo);
    demo_start_s_ = now_s;
  }
  if (!moving_) return;
  if (ready_s_ < 0 && simulated_->done.load(std::memory_order_acquire)) {
    if (!simulated_->error.empty()) {
      const std::string reason = "simulator error: " + simulated_->error;
      Finish(-1, &reason);
      return;
    }
    ready_s_ = now_s;
  }
  if (ready_s_ < 0) return;
  Record(Played(now_s));
  if (Played(now_s) >= simulated_->video.t_s.back()) Finish(simulated_->video.t_s.back(), nullptr);
}

// The frames the camera has taken by `played_s` of the episode, as they come.
void ServedStretch::Record(double played_s) {
  const Simulated& s = *simulated_;
  for (std::size_t i = episode_.t_s.size(); i < s.video.t_s.size() && s.video.t_s[i] <= played_s + 1e-9; ++i) {
    episode_.t_s.push_back(s.video.t_s[i]);
    episode_.q.push_back(link::WirePositions(robot_, s.video.q_robot[i], s.gripper_closed[i]));
    episode_.colour_png.push_back(s.colour_png[i]);
    episode_.depth_png.push_back(s.depth_png[i]);
  }
}

void ServedStretch::Halt(const std::string& reason) {
  if (moving_) Finish(Played(now_s_), &reason);
}

// The episode ends: every frame when it ran to its end, those up to `played_s` when halted.
void ServedStretch::Finish(double played_s, const std::string* halt_reason) {
  const Simulated& s = *simulated_;
  if (ready_s_ >= 0) Record(played_s);
  bool success = false;
  if (halt_reason != nullptr) {
    episode_.stopped = true;
    episode_.stop_reason = *halt_reason;
    success = !episode_.t_s.empty() && IsSuccess(task_, s.object_q[episode_.t_s.size() - 1]);
  } else {
    episode_.stopped = s.video.stopped;
    episode_.stop_reason = s.video.stop_reason;
    success = s.success;
  }
  episode_.extra = {{"sim", {{"task", task_.name}, {"success", success}}}};
  moving_ = false;
  if (options_.manual_resets && !episode_.t_s.empty()) {
    // As in a real kitchen: the robot where it stopped, the kitchen as the episode left it.
    const std::size_t last = episode_.t_s.size() - 1;
    q_now_ = s.video.q_robot[last];
    kitchen_now_ = KitchenPositions(task_, s.object_q[last]);
  }
}

// The camera at its full resolution: the kitchen and the robot as they are now, the tag card on
// the gripper when it is mounted, each capture with its own sensor noise.
link::CaptureRecord ServedStretch::Capture() {
  if (demo_start_s_ >= 0) return DemoCapture();
  if (!capture_view_) capture_view_ = std::make_unique<SimKitchenView>(task_, robot_, 1.0);
  const Eigen::VectorXd q = PositionsNow(nullptr);
  std::vector<RenderTag> tags;
  if (options_.robot.tag_card) tags.push_back(TagCardAt(*options_.robot.tag_card, robot_, q, task_.X_WB, kLabelTag));
  RgbdOptions rgbd = options_.robot.rgbd;
  rgbd.seed = options_.robot.rgbd.seed * 0x9E3779B97F4A7C15ull + 0xCA97u + static_cast<std::uint64_t>(captures_++);
  const RgbdFrame f = capture_view_->Render(kitchen_now_, &q, rgbd, {}, tags);
  return {link::WirePositions(robot_, q, false), link::EncodePng(f.colour_bgr), link::EncodePng(f.depth_mm)};
}

// A person demonstrating: the demonstration's frame at this moment (the robot parked out of the
// picture, as in the simulated demonstrations), and which frame it is, for `whirl sim detect`.
link::CaptureRecord ServedStretch::DemoCapture() {
  const int frame = static_cast<int>((now_s_ - demo_start_s_) * demo_->truth().fps);
  if (frame >= demo_->num_frames()) {
    demo_start_s_ = -1;
    return Capture();
  }
  const HumanDemoFrame f = demo_->Frame(frame);
  link::CaptureRecord c{link::WirePositions(robot_, q_now_, false), link::EncodePng(f.rgbd.colour_bgr),
                        link::EncodePng(f.rgbd.depth_mm)};
  c.extra = {{"sim", {{"task", task_.name}, {"demo_frame", frame}, {"demo_seed", demo_->truth().seed}}}};
  return c;
}

}  // namespace whirl::sim
