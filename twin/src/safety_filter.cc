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

}  // namespace whirl::twin
