#include "whirl/prior/reach.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "phases.h"

namespace whirl::prior {

using Eigen::Vector3d;
using internal::ArcLength;
using internal::HalfWayAlong;

void KeepWithinReach(HumanPrior& prior, const twin::RobotModel& robot, const twin::StretchIk& ik,
                     const Eigen::VectorXd& q_start, const ReachOptions& options) {
  if (!(options.margin_m >= 0.0) || !(options.margin_rad >= 0.0)) {
    throw std::invalid_argument("ReachOptions: margin_m and margin_rad must be >= 0");
  }
  if (!(options.retract_clearance_m >= 0.0)) {
    throw std::invalid_argument("ReachOptions: retract_clearance_m must be >= 0");
  }
  const twin::Psi& psi = prior.psi;
  // The joint whose range (less the margin) `p_BG` at Ψ's orientation leaves; "" when none.
  auto outside = [&](const Vector3d& p_BG) -> std::string {
    const twin::IkSolution s =
        ik.Solve({p_BG, psi.yaw_rad(), psi.pitch_rad(), psi.roll_rad()}, q_start);
    if (!s.solved) return "ik";
    for (const twin::Joint& j : robot.joints()) {
      if (j.q_index < 0 || !std::isfinite(j.lower) || !std::isfinite(j.upper)) continue;
      const double m = j.type == twin::JointType::kPrismatic ? options.margin_m : options.margin_rad;
      const double q = s.q[j.q_index];
      if (q < j.lower + m || q > j.upper - m) return j.name;
    }
    return "";
  };
  // The pointing direction at Ψ's wrist angles (as MakeTrajectory's): wrist roll -> grasp centre.
  Vector3d pointing = -Vector3d::UnitY();
  {
    const twin::IkSolution s = ik.Solve(
        {psi.w_interaction(), psi.yaw_rad(), psi.pitch_rad(), psi.roll_rad()}, q_start);
    if (!s.solved) return;
    const std::vector<Pose> X_BL = robot.ForwardKinematics(s.q);
    const int roll_link = robot.joints()[robot.JointIndex("joint_wrist_roll")].child_link;
    pointing = (X_BL[ik.grasp_link()].translation() - X_BL[roll_link].translation()).normalized();
  }
  // Joints move linearly along a line at a fixed orientation: the point and its retract suffice.
  auto limiting_joint = [&](const Vector3d& p_BG) -> std::string {
    std::string joint = outside(p_BG);
    if (joint.empty()) joint = outside(p_BG - options.retract_clearance_m * pointing);
    return joint;
  };
  if (limiting_joint(psi.w_mid()).empty() && limiting_joint(psi.w_end()).empty()) return;
  if (!outside(psi.w_interaction()).empty() || prior.track.empty()) return;

  const int first_frame = prior.track.front().frame;
  const int i0 = prior.frame_interaction - first_frame, i1 = prior.frame_end - first_frame;
  if (i0 < 0 || i1 >= static_cast<int>(prior.track.size()) || i1 <= i0) return;
  // The contact segment's track, and its last point before it first leaves the range.
  std::vector<int> valid;
  int last = -1;
  std::string joint;
  for (int i = i0; i <= i1; ++i) {
    const Vector3d& p = prior.track[i].p_BH;
    if (!p.allFinite()) continue;
    valid.push_back(i);
    if (!joint.empty()) continue;
    joint = limiting_joint(p);
    if (joint.empty()) last = static_cast<int>(valid.size()) - 1;
  }
  if (joint.empty()) {
    // Every track point is reachable but a waypoint is not (it is not a track point: never, as
    // extracted; a Ψ edited by hand): nothing to follow back along.
    return;
  }
  if (last <= 0) return;  // not even the first step after w_interaction is reachable
  const Vector3d end = prior.track[valid[last]].p_BH;
  const Vector3d mid = HalfWayAlong(prior.track, valid, last).p_B;
  for (int d = 0; d < 3; ++d) {
    prior.psi.v[3 + d] = mid[d];
    prior.psi.v[6 + d] = end[d];
  }
  prior.reach.limited = true;
  prior.reach.joint = joint;
  prior.reach.frame_end = prior.track[valid[last]].frame;
  prior.reach.t_end_s = prior.track[valid[last]].t_s;
  const double whole = ArcLength(prior.track, valid, static_cast<int>(valid.size()) - 1);
  prior.reach.kept_arc_fraction = whole > 0.0 ? ArcLength(prior.track, valid, last) / whole : 1.0;
}

}  // namespace whirl::prior
