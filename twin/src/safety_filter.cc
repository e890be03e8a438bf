#include "whirl/twin/robot.h"

#include <utility>

namespace whirl::twin {

std::optional<ScreenedTrajectory> SafetyFilter::Check(Trajectory trajectory,
                                                      Verdict* verdict) const {
  Verdict v = screen_.Check(trajectory);
  if (v.ok && (trajectory.steps.empty() || trajectory.ik_failure)) {
    // The screen reports an IK failure itself; an empty trajectory has nothing to execute.
    v.ok = false;
    v.reason = "ik";
    v.detail = trajectory.ik_failure.value_or("an empty trajectory");
  }
  if (verdict != nullptr) *verdict = v;
  if (!v.ok) return std::nullopt;
  return ScreenedTrajectory(std::move(trajectory), std::move(v));
}

Verdict SafetyFilter::CheckStart(const Eigen::VectorXd& q_start) const {
  Trajectory still;
  TrajectoryStep step;
  step.q = q_start;
  still.steps.push_back(step);
  return screen_.Check(still);
}

std::string StartPostureMessage(const Verdict& v) {
  std::string s = "the start posture fails the screen: " + v.reason;
  if (!v.link.empty()) s += " at " + v.link;
  if (!v.detail.empty()) s += " (" + v.detail + ")";
  return s + "; every sample from it would be rejected at step 0: start from a posture the twin's screen passes";
}

}  // namespace whirl::twin
