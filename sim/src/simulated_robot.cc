#include "whirl/sim/simulated_robot.h"

#include <stdexcept>
#include <utility>

namespace whirl::sim {

bool SimulatedRobotOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& s) {
    if (why != nullptr) *why = s;
    return false;
  };
  if (!(frame_period_s > 0.0)) return fail("frame_period_s must be > 0");
  if (!(scale > 0.0 && scale <= 1.0)) return fail("scale must be in (0, 1]");
  if (!(settle_s >= 0.0)) return fail("settle_s must be >= 0");
  std::string execution_why;
  if (!execution.IsValid(&execution_why)) return fail("execution: " + execution_why);
  return true;
}

namespace {
SimulatedRobotOptions Checked(const SimulatedRobotOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("SimulatedRobotOptions: " + why);
  return options;
}
}  // namespace

SimulatedRobot::SimulatedRobot(const Task& task, const twin::RobotModel& robot,
                               const SimulatedRobotOptions& options)
    : task_(task),
      robot_(robot),
      options_(Checked(options)),
      view_(task, robot, options.scale),
      camera_(view_.camera()),
      start_(StartPositions(task, robot)) {}

twin::RobotVideo SimulatedRobot::Execute(const twin::ScreenedTrajectory& screened, std::uint64_t episode) {
  return Play(screened.trajectory(), episode);
}

twin::RobotVideo SimulatedRobot::Play(const twin::Trajectory& trajectory, std::uint64_t episode,
                                      const Eigen::VectorXd* q_kitchen_start) {
  twin::RobotVideo video;
  last_object_q_.clear();
  last_gripper_closed_.clear();
  const int object_q = task_.kitchen.joints()[task_.kitchen.JointIndex(task_.object_joint)].q_index;
  RgbdOptions rgbd = options_.rgbd;
  int frame = 0;
  const auto on_frame = [&](const EpisodeFrame& f) {
    // One noise seed per frame, from the options' seed, the episode and the frame.
    rgbd.seed = options_.rgbd.seed * 0x9E3779B97F4A7C15ull + episode * 1000003ull +
                static_cast<std::uint64_t>(frame++);
    std::vector<RenderTag> tags;
    if (options_.tag_card) tags.push_back(TagCardAt(*options_.tag_card, robot_, f.q_robot, task_.X_WB, kLabelTag));
    RgbdFrame r = view_.Render(f.q_kitchen, &f.q_robot, rgbd, {}, tags);
    video.colour.push_back(std::move(r.colour_bgr));
    video.depth.push_back(std::move(r.depth_mm));
    video.q_robot.push_back(f.q_robot);
    video.t_s.push_back(f.t_s);
    last_object_q_.push_back(f.q_kitchen[object_q]);
    last_kitchen_q_ = f.q_kitchen;
    last_gripper_closed_.push_back(f.gripper_closed);
  };
  last_outcome_ = RunEpisode(task_, robot_,
                                   WithExecutionError(robot_, trajectory, options_.execution, episode),
                                   options_.physics, on_frame,
                                   options_.frame_period_s, options_.settle_s, q_kitchen_start);
  has_outcome_ = true;
  video.stopped = last_outcome_.stopped;
  video.stop_reason = last_outcome_.stop_reason;
  return video;
}

std::optional<bool> SimulatedRobot::LastSuccess() const {
  if (!has_outcome_) return std::nullopt;
  return last_outcome_.success;
}

}  // namespace whirl::sim
