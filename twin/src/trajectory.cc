#include "whirl/twin/trajectory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace whirl::twin {
namespace {

struct Builder {
  const RobotModel& model;
  const StretchIk& ik;
  const TrajectoryOptions& options;
  Eigen::VectorXd speeds;
  std::vector<bool> revolute;  // per position
  int q_lift = -1, q_base_x = -1;
  std::vector<int> q_arm;
  Trajectory out;
  std::vector<Pose> X;

  double StepDuration(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
    double t = 0;
    for (int i = 0; i < a.size(); ++i) {
      double v = speeds[i];
      if (i == q_base_x) {
        double arm = 0;
        for (int k : q_arm) arm += b[k];
        if (b[q_lift] >= 0.3 || arm >= 0.03) v = std::min(v, options.base_speed_unstowed);
      }
      t = std::max(t, std::abs(b[i] - a[i]) / v);
    }
    return t;
  }

  void Push(const Eigen::VectorXd& q, Segment segment, bool closed, const Eigen::Vector3d& p,
            bool contact, double extra_s = 0.0) {
    TrajectoryStep s;
    s.q = q;
    s.segment = segment;
    s.gripper_closed = closed;
    s.p_BG = p;
    s.contact_allowed = contact;
    s.t_s = out.steps.empty() ? 0.0
                              : out.steps.back().t_s + StepDuration(out.steps.back().q, q) + extra_s;
    out.steps.push_back(std::move(s));
  }

  Eigen::Vector3d Grasp(const Eigen::VectorXd& q) {
    model.ForwardKinematics(q, &X);
    return X[ik.grasp_link()].translation();
  }

  // Joint-space interpolation, subdivided to the step limits.
  void JointMove(const Eigen::VectorXd& from, const Eigen::VectorXd& to, Segment segment,
                 bool closed, bool contact = false) {
    const Eigen::VectorXd d = to - from;
    double n = (Grasp(to) - Grasp(from)).norm() / options.max_step_m;
    for (int i = 0; i < d.size(); ++i) {
      n = std::max(n, std::abs(d[i]) / (revolute[i] ? options.max_step_rad : options.max_step_m));
    }
    const int steps = std::max(1, static_cast<int>(std::ceil(n - 1e-9)));
    for (int k = 1; k <= steps; ++k) {
      const Eigen::VectorXd q = from + d * (static_cast<double>(k) / steps);
      Push(q, segment, closed, Grasp(q), contact);
    }
  }

  // Straight line of the grasp centre at fixed wrist angles, IK per step. False on IK failure.
  bool LineMove(const Eigen::Vector3d& from, const Eigen::Vector3d& to, const Psi& psi,
                Segment segment, bool closed, bool contact) {
    const int steps =
        std::max(1, static_cast<int>(std::ceil((to - from).norm() / options.max_step_m - 1e-9)));
    for (int k = 1; k <= steps; ++k) {
      const Eigen::Vector3d p = from + (to - from) * (static_cast<double>(k) / steps);
      const IkSolution sol =
          ik.Solve({p, psi.yaw_rad(), psi.pitch_rad(), psi.roll_rad()}, out.steps.back().q);
      if (!sol.solved) {
        out.ik_failure = sol.reason;
        out.ik_failure_step = static_cast<int>(out.steps.size());
        return false;
      }
      Push(sol.q, segment, closed, p, contact);
    }
    return true;
  }
};

}  // namespace

bool TrajectoryOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(approach_m > 0) || !(retract_m >= 0)) return fail("approach_m must be > 0, retract_m >= 0");
  if (!(max_step_m > 0) || !(max_step_rad > 0)) return fail("max_step_m and max_step_rad must be > 0");
  if (!(gripper_s >= 0)) return fail("gripper_s must be >= 0");
  for (const auto& [name, v] : speeds) {
    if (!(v > 0)) return fail("speed of " + name + " must be > 0");
  }
  if (!(fallback_speed > 0) || !(base_speed_unstowed > 0)) return fail("speeds must be > 0");
  return true;
}

Eigen::VectorXd DefaultSpeeds(const RobotModel& model, const TrajectoryOptions& options) {
  Eigen::VectorXd v = Eigen::VectorXd::Constant(model.num_positions(), options.fallback_speed);
  for (const Joint& j : model.joints()) {
    if (j.q_index < 0) continue;
    const auto it = options.speeds.find(j.name);
    for (int k = 0; k < j.num_positions(); ++k) {
      v[j.q_index + k] = it != options.speeds.end() ? it->second : options.fallback_speed;
    }
  }
  return v;
}

namespace {
Builder MakeBuilder(const RobotModel& model, const StretchIk& ik, const TrajectoryOptions& options) {
  Builder b{model, ik, options, DefaultSpeeds(model, options), {}, -1, -1, {}, {}, {}};
  b.revolute.assign(model.num_positions(), false);
  for (const Joint& j : model.joints()) {
    if (j.type == JointType::kRevolute || j.type == JointType::kContinuous) b.revolute[j.q_index] = true;
  }
  b.q_lift = model.joints()[model.JointIndex("joint_lift")].q_index;
  b.q_base_x = model.joints()[model.JointIndex("translate_mobile_base")].q_index;
  for (const char* name : {"joint_arm", "joint_arm_l0", "joint_arm_l1", "joint_arm_l2", "joint_arm_l3"}) {
    if (model.HasJoint(name)) b.q_arm.push_back(model.joints()[model.JointIndex(name)].q_index);
  }
  b.X.resize(model.links().size());
  return b;
}
}  // namespace

namespace {
void CheckMove(const RobotModel& model, const Eigen::VectorXd& from, const Eigen::VectorXd& to,
               const TrajectoryOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("trajectory options: " + why);
  if (from.size() != model.num_positions() || to.size() != model.num_positions()) {
    throw std::invalid_argument("joint move: postures of " + std::to_string(from.size()) + " and " +
                                std::to_string(to.size()) + " positions, the model has " +
                                std::to_string(model.num_positions()));
  }
}
}  // namespace

Trajectory MakeJointMove(const RobotModel& model, const StretchIk& ik, const Eigen::VectorXd& from,
                         const Eigen::VectorXd& to, const TrajectoryOptions& options) {
  CheckMove(model, from, to, options);
  Builder b = MakeBuilder(model, ik, options);
  b.Push(from, Segment::kToPreContact, false, b.Grasp(from), false);
  b.JointMove(from, to, Segment::kToPreContact, false);
  return std::move(b.out);
}

Trajectory MakeReturnMove(const RobotModel& model, const StretchIk& ik, const Eigen::VectorXd& from,
                          const Eigen::VectorXd& to, const TrajectoryOptions& options) {
  CheckMove(model, from, to, options);
  Builder b = MakeBuilder(model, ik, options);
  b.out.w_interaction = b.Grasp(from);
  b.Push(from, Segment::kRetract, false, b.out.w_interaction, true);
  // Leave: the arm in by up to retract_m (never past the target's arm), the gripper open, the
  // contact zone around where the gripper stopped.
  Eigen::VectorXd out = from;
  for (int k : b.q_arm) {
    const double in = std::max(to[k], from[k] - options.retract_m / static_cast<double>(b.q_arm.size()));
    out[k] = std::min(from[k], in);
  }
  b.JointMove(from, out, Segment::kRetract, false, /*contact=*/true);
  b.JointMove(out, to, Segment::kToPreContact, false);
  return std::move(b.out);
}

Trajectory MakeTrajectory(const RobotModel& model, const StretchIk& ik,
                          const Eigen::VectorXd& q_start, const Psi& psi,
                          const TrajectoryOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("trajectory options: " + why);
  if (q_start.size() != model.num_positions()) {
    throw std::invalid_argument("trajectory: start posture has " + std::to_string(q_start.size()) +
                                " positions, the model " + std::to_string(model.num_positions()));
  }
  Builder b = MakeBuilder(model, ik, options);
  Trajectory& out = b.out;
  out.w_interaction = psi.w_interaction();
  b.Push(q_start, Segment::kToPreContact, false, b.Grasp(q_start), false);

  // The pointing direction at Ψ's wrist angles: from the wrist-roll link to the grasp centre.
  const IkSolution at_contact =
      ik.Solve({psi.w_interaction(), psi.yaw_rad(), psi.pitch_rad(), psi.roll_rad()}, q_start);
  if (!at_contact.solved) {
    out.ik_failure = at_contact.reason;
    out.ik_failure_step = 1;
    return out;
  }
  model.ForwardKinematics(at_contact.q, &b.X);
  const int roll_link = model.joints()[model.JointIndex("joint_wrist_roll")].child_link;
  Eigen::Vector3d pointing = b.X[ik.grasp_link()].translation() - b.X[roll_link].translation();
  pointing.normalize();
  const Eigen::Vector3d pre = psi.w_interaction() - options.approach_m * pointing;
  // The retract goes back `retract_m` along the pointing direction, or less where that would take
  // a joint past its limit (the arm fully in): stretch_body clamps commands to the joints' soft
  // limits likewise, so the real robot would stop there. Only when w_end itself is within limits.
  Eigen::Vector3d retract = psi.w_end() - options.retract_m * pointing;
  {
    auto within = [&](double d) {
      const IkSolution s = ik.Solve({psi.w_end() - d * pointing, psi.yaw_rad(), psi.pitch_rad(), psi.roll_rad()},
                                    at_contact.q);
      return s.solved && s.within_limits;
    };
    if (!within(options.retract_m) && within(0.0)) {
      double lo = 0.0, hi = options.retract_m;  // within(lo), !within(hi)
      for (int k = 0; k < 30; ++k) {
        const double mid = 0.5 * (lo + hi);
        (within(mid) ? lo : hi) = mid;
      }
      retract = psi.w_end() - lo * pointing;
    }
  }
  out.waypoints = {pre, psi.w_interaction(), psi.w_mid(), psi.w_end(), retract};

  // 1. Start posture -> pre-contact, in joint space.
  const IkSolution at_pre = ik.Solve({pre, psi.yaw_rad(), psi.pitch_rad(), psi.roll_rad()}, q_start);
  if (!at_pre.solved) {
    out.ik_failure = at_pre.reason;
    out.ik_failure_step = 1;
    return out;
  }
  b.JointMove(q_start, at_pre.q, Segment::kToPreContact, false);
  // 2. Straight to w_interaction, then close the gripper (a dwell at the contact).
  if (!b.LineMove(pre, psi.w_interaction(), psi, Segment::kApproach, false, false)) return out;
  const bool closed = psi.gripper_closed();
  out.steps.back().contact_allowed = true;
  if (closed) {
    b.Push(out.steps.back().q, Segment::kApproach, true, psi.w_interaction(), true, options.gripper_s);
  }
  // 3. The interaction.
  if (!b.LineMove(psi.w_interaction(), psi.w_mid(), psi, Segment::kInteraction, closed, true)) return out;
  if (!b.LineMove(psi.w_mid(), psi.w_end(), psi, Segment::kInteraction, closed, true)) return out;
  // 4. Open, retract, return to the start.
  if (closed) b.Push(out.steps.back().q, Segment::kRetract, false, psi.w_end(), true, options.gripper_s);
  if (!b.LineMove(psi.w_end(), retract, psi, Segment::kRetract, false, false)) return out;
  b.JointMove(out.steps.back().q, q_start, Segment::kRetract, false);
  return out;
}

}  // namespace whirl::twin
