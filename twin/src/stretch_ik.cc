#include "whirl/twin/stretch_ik.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/LU>

namespace whirl::twin {
namespace {

int PositionOf(const RobotModel& model, const std::string& joint) {
  const Joint& j = model.joints()[model.JointIndex(joint)];
  if (j.q_index < 0) throw std::invalid_argument("Stretch IK: joint '" + joint + "' is fixed");
  return j.q_index;
}

}  // namespace

StretchIk::StretchIk(const RobotModel& model, const std::string& grasp_link) : model_(model) {
  grasp_link_ = model.LinkIndex(grasp_link);
  q_base_x_ = PositionOf(model, "translate_mobile_base");
  q_base_yaw_ = PositionOf(model, "rotate_mobile_base");
  q_lift_ = PositionOf(model, "joint_lift");
  if (model.HasJoint("joint_arm")) {
    q_arm_ = {PositionOf(model, "joint_arm")};
  } else {
    for (const char* name : {"joint_arm_l0", "joint_arm_l1", "joint_arm_l2", "joint_arm_l3"}) {
      q_arm_.push_back(PositionOf(model, name));
    }
  }
  q_yaw_ = PositionOf(model, "joint_wrist_yaw");
  q_pitch_ = PositionOf(model, "joint_wrist_pitch");
  q_roll_ = PositionOf(model, "joint_wrist_roll");
  for (size_t j = 0; j < model.joints().size(); ++j) {
    if (model.joints()[j].q_index >= 0) limited_joints_.push_back(static_cast<int>(j));
  }
}

void StretchIk::SetArm(Eigen::VectorXd& q, double extension) const {
  for (int i : q_arm_) q[i] = extension / static_cast<double>(q_arm_.size());
}

IkSolution StretchIk::Solve(const GraspTarget& target, const Eigen::VectorXd& q_seed) const {
  IkSolution out;
  if (!target.p_BG.allFinite() || !std::isfinite(target.yaw_rad) ||
      !std::isfinite(target.pitch_rad) || !std::isfinite(target.roll_rad)) {
    out.reason = "non-finite target";
    return out;
  }
  Eigen::VectorXd q = q_seed;
  q[q_yaw_] = target.yaw_rad - q_seed[q_base_yaw_];
  q[q_pitch_] = target.pitch_rad;
  q[q_roll_] = target.roll_rad;
  q[q_base_x_] = 0.0;
  q[q_lift_] = 0.0;
  SetArm(q, 0.0);
  // The three prismatic joints move the grasp centre along fixed directions: one unit of each
  // gives a column of the (constant) Jacobian.
  std::vector<Pose> X(model_.links().size());
  model_.ForwardKinematics(q, &X);
  const Eigen::Vector3d p0 = X[grasp_link_].translation();
  Eigen::Matrix3d J;
  auto column = [&](int c, auto&& move) {
    Eigen::VectorXd dq = q;
    move(dq);
    model_.ForwardKinematics(dq, &X);
    J.col(c) = X[grasp_link_].translation() - p0;
  };
  column(0, [&](Eigen::VectorXd& d) { d[q_base_x_] = 1.0; });
  column(1, [&](Eigen::VectorXd& d) { d[q_lift_] = 1.0; });
  column(2, [&](Eigen::VectorXd& d) { SetArm(d, 1.0); });
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(J);
  if (lu.rank() < 3 || std::abs(J.determinant()) < 1e-6) {
    out.reason = "the base translation, lift and arm cannot reach the target at this base "
                 "rotation (their directions are not independent)";
    return out;
  }
  const Eigen::Vector3d x = lu.solve(target.p_BG - p0);
  q[q_base_x_] = x[0];
  q[q_lift_] = x[1];
  SetArm(q, x[2]);
  out.solved = true;
  out.q = q;
  out.within_limits = true;
  for (int j : limited_joints_) {
    const Joint& joint = model_.joints()[j];
    for (int k = 0; k < joint.num_positions(); ++k) {
      const double v = q[joint.q_index + k];
      if (v < joint.lower - 1e-9 || v > joint.upper + 1e-9) {
        if (out.within_limits) {
          std::ostringstream msg;
          msg.precision(3);
          msg << joint.name << " would be " << v << " (limits " << joint.lower << " .. "
              << joint.upper << ")";
          out.reason = msg.str();
          out.joint = joint.name;
        }
        out.within_limits = false;
      }
    }
  }
  return out;
}

GraspTarget StretchIk::GraspOf(const Eigen::VectorXd& q) const {
  GraspTarget t;
  t.p_BG = model_.ForwardKinematics(q)[grasp_link_].translation();
  t.yaw_rad = q[q_yaw_] + q[q_base_yaw_];
  t.pitch_rad = q[q_pitch_];
  t.roll_rad = q[q_roll_];
  return t;
}

}  // namespace whirl::twin
