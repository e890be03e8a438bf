#pragma once
/// @file f_map's reach: the prior kept where the Stretch's joints can follow the hand (docs/prior.md,
/// "Reach").

#include <Eigen/Core>

#include "whirl/prior/prior.h"
#include "whirl/twin/robot_model.h"
#include "whirl/twin/stretch_ik.h"

namespace whirl::prior {

/// f_map's reach (docs/prior.md, "7. f_map: reach"): how far inside its joint limits the robot
/// must stay.
struct ReachOptions {
  /// Kept from each end of every limited prismatic joint (m) and revolute joint (rad).
  double margin_m = 0.02;
  double margin_rad = 0.05;
  /// Room kept behind w_end to back the gripper off the handle along its pointing direction before
  /// the return to the start posture moves the base (the trajectory's retract is 10 cm, shortened
  /// at the joints' limits: docs/notation.md, "The trajectory"): the fingertips reach 3.4 cm past
  /// the grasp centre, a bar is up to 2.4 cm thick, and 1 cm clears it.
  double retract_clearance_m = 0.07;
};

/// The robot follows the human's hand only as far as its joints allow, as stretch_body's soft
/// limits stop a real Stretch: when the hand's track, from t_interaction to t_end, leaves the
/// joint ranges (less the margins) at Ψ's gripper orientation, or leaves no room to retract
/// `retract_clearance_m` from it, Ψ's w_end becomes the track's last
/// point before it does and w_mid the point half way along the track's arc up to there
/// (prior.reach says so; h_mid_B and h_end_B keep the human's). Along a straight line at a fixed
/// orientation the Stretch's joints move linearly, so a segment between two reachable points is
/// reachable. Ψ is left as it is when the whole track is reachable, and when w_interaction or the
/// track's first point after it is not (the screen then rejects Ψ with its reason). `q_start`
/// gives the joints the IK holds (the base rotation). Throws std::invalid_argument for negative
/// margins.
void KeepWithinReach(HumanPrior& prior, const twin::RobotModel& robot, const twin::StretchIk& ik,
                     const Eigen::VectorXd& q_start, const ReachOptions& options = {});

}  // namespace whirl::prior
