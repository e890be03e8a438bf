#include "whirl/sim/prior_trial.h"

#include <cmath>
#include <map>
#include <stdexcept>

#include "whirl/prior/detections.h"
#include "whirl/sim/kitchen_view.h"
#include "whirl/twin/trajectory.h"

namespace whirl::sim {

PriorTrial RunPriorTrial(const Task& task, const twin::RobotModel& robot,
                         const twin::StretchIk& ik, std::uint64_t seed, const Pose& X_BC,
                         const PriorTrialOptions& options) {
  PriorTrial trial;
  trial.task = task.name;
  trial.seed = seed;
  SimHumanOptions human = options.human;
  human.seed = seed;
  human.segmenter.enabled = false;  // the prior reads no person mask (its own random stream)
  const SimulatedHumanDemo demo(task, human);
  trial.truth = demo.truth();

  // The video as the detector and the depth camera give it. Frames without a hand in view are
  // not rendered: the prior never reads their depth.
  prior::Detections detections;
  std::map<int, cv::Mat> depth;
  for (int i = 0; i < demo.num_frames(); ++i) {
    HumanDemoFrame f = demo.Frame(i, /*render_out_of_view=*/false);
    detections.frames.push_back(std::move(f.detections));
    if (!f.rgbd.depth_mm.empty()) depth[i] = std::move(f.rgbd.depth_mm);
  }
  const std::string source = task.name + " demonstration (seed " + std::to_string(seed) + ")";
  detections.source = source;
  try {
    const prior::DepthForFrame depth_for_frame = [&](int frame) {
      const auto it = depth.find(frame);
      if (it == depth.end()) {
        throw std::invalid_argument(source + ": no depth frame " + std::to_string(frame));
      }
      return it->second;
    };
    trial.prior =
        prior::ExtractHumanPrior(detections, depth_for_frame, demo.camera(), X_BC, options.prior);
    trial.prior_ok = true;
  } catch (const std::invalid_argument& e) {
    trial.prior_error = e.what();
    return trial;
  }
  const prior::HumanPrior& prior = trial.prior;
  const HumanDemoTruth& truth = trial.truth;
  trial.error_interaction_m = (prior.h_interaction_B - truth.h_interaction_B).norm();
  trial.error_mid_m = (prior.h_mid_B - truth.h_mid_B).norm();
  trial.error_end_m = (prior.h_end_B - truth.h_end_B).norm();
  trial.frame_error_interaction = prior.frame_interaction - truth.frame_interaction;
  trial.frame_error_end = prior.frame_end - truth.frame_end;

  const Eigen::VectorXd q_start = StartPositions(task, robot);
  if (options.keep_within_reach) prior::KeepWithinReach(trial.prior, robot, ik, q_start, options.reach);
  {
    // The closing axis (x of the grasp link) where Ψ puts the gripper, from the robot model.
    const twin::GraspTarget target{prior.psi.w_interaction(), prior.psi.yaw_rad(),
                                   prior.psi.pitch_rad(), prior.psi.roll_rad()};
    const twin::IkSolution s = ik.Solve(target, q_start);
    if (s.solved) {
      const std::vector<Pose> X_BL = robot.ForwardKinematics(s.q);
      const Eigen::Vector3d closing_B = X_BL[ik.grasp_link()].linear().col(0);
      trial.closing_to_bar_rad =
          std::acos(std::min(1.0, std::abs(closing_B.dot(truth.knuckle_axis_B))));
    }
  }

  const twin::Trajectory trajectory =
      twin::MakeTrajectory(robot, ik, q_start, prior.psi, options.dry_run.trajectory);
  if (options.screen) {
    const twin::Scene scene = SimScene(task, robot, X_BC, options.dry_run.scene, seed);
    const twin::Screen screen(robot, scene, options.dry_run.screen);
    trial.verdict = screen.Check(trajectory);
  } else if (trajectory.ik_failure) {
    trial.verdict.ok = false;
    trial.verdict.reason = "ik";
    trial.verdict.step = trajectory.ik_failure_step;
    trial.verdict.detail = *trajectory.ik_failure;
  }
  if (!trial.verdict.ok) return trial;
  trial.executed = true;
  trial.outcome = RunEpisode(
      task, robot, WithExecutionError(robot, trajectory, options.execution, seed), options.physics);
  trial.success = trial.outcome.success;
  return trial;
}

}  // namespace whirl::sim
