#include "whirl/sim/execution_error.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "whirl/common/split_mix.h"

namespace whirl::sim {

bool ExecutionErrorOptions::IsValid(std::string* why) const {
  for (const auto& [name, r] : resolution) {
    if (!(r >= 0) || !std::isfinite(r)) {
      if (why != nullptr) *why = "resolution of " + name + " must be finite and >= 0";
      return false;
    }
  }
  return true;
}

twin::Trajectory WithExecutionError(const twin::RobotModel& model, const twin::Trajectory& commanded,
                              const ExecutionErrorOptions& options, std::uint64_t seed) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("execution error options: " + why);
  if (!options.enabled || commanded.steps.size() < 2) return commanded;
  struct Perturbed {
    int q_index;
    double half_range, lower, upper;
  };
  std::vector<Perturbed> joints;
  for (const auto& [name, r] : options.resolution) {
    if (!model.HasJoint(name) || r == 0) continue;
    const twin::Joint& j = model.joints()[model.JointIndex(name)];
    if (j.q_index < 0) continue;
    joints.push_back({j.q_index, 0.5 * r, j.lower, j.upper});
  }
  twin::Trajectory out = commanded;
  if (joints.empty()) return out;

  const std::vector<twin::TrajectoryStep>& steps = commanded.steps;
  const size_t n = steps.size();
  // Progress along the commanded motion; a move's error is interpolated by it, so a step that
  // does not move (the gripper closing) does not change the error.
  std::vector<double> s(n, 0.0);
  for (size_t k = 1; k < n; ++k) {
    s[k] = s[k - 1] + (steps[k].p_BG - steps[k - 1].p_BG).norm() + (steps[k].q - steps[k - 1].q).norm();
  }
  auto at_waypoint = [&](size_t k) {
    for (const Eigen::Vector3d& w : commanded.waypoints) {
      if ((steps[k].p_BG - w).norm() < 1e-6) return true;
    }
    return false;
  };
  std::mt19937_64 rng(SplitMix(SplitMix(options.seed) ^ seed));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd e_prev = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(joints.size()));
  size_t a = 0;  // the previous move's end
  for (size_t b = 1; b < n; ++b) {
    const bool move_end = b + 1 == n || steps[b + 1].segment != steps[b].segment || at_waypoint(b);
    if (!move_end) continue;
    Eigen::VectorXd e_b = e_prev;
    const double length = s[b] - s[a];
    if (length > 1e-9) {
      for (size_t i = 0; i < joints.size(); ++i) e_b[i] = joints[i].half_range * unit(rng);
    }
    for (size_t k = a + 1; k <= b; ++k) {
      const double f = length > 1e-9 ? (s[k] - s[a]) / length : 1.0;
      for (size_t i = 0; i < joints.size(); ++i) {
        double& q = out.steps[k].q[joints[i].q_index];
        q = std::clamp(q + e_prev[i] + f * (e_b[i] - e_prev[i]), joints[i].lower, joints[i].upper);
      }
    }
    e_prev = e_b;
    a = b;
  }
  return out;
}

}  // namespace whirl::sim
