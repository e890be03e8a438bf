// The motion of the simulated human demonstration: minimum-jerk profiles and paths (Flash and
// Hogan 1985), and where the hands and the object are at a time (SimulatedHumanDemo::Plan).
// The method and the source of every number: docs/simulated-kitchen.md.

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "human_demo_internal.h"
#include "whirl/sim/kitchen_view.h"

namespace whirl::sim {
namespace internal {

// --- Minimum-jerk profiles (Flash and Hogan 1985). ---
double MinJerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

// The quintic with given position, velocity and acceleration at both ends.
Quintic QuinticHermite(const Vector3d& p0, const Vector3d& v0, const Vector3d& p1,
                       const Vector3d& v1, double T) {
  Quintic q;
  const Vector3d h = p1 - (p0 + v0 * T);
  const Vector3d hv = v1 - v0;
  q.c.row(0) = p0.transpose();
  q.c.row(1) = v0.transpose();
  q.c.row(3) = ((10.0 * h - 4.0 * hv * T) / std::pow(T, 3)).transpose();
  q.c.row(4) = ((-15.0 * h + 7.0 * hv * T) / std::pow(T, 4)).transpose();
  q.c.row(5) = ((6.0 * h - 3.0 * hv * T) / std::pow(T, 5)).transpose();
  return q;
}

// Solves the two quintics of a ViaPath (human_demo_internal.h).
ViaPath SolveViaPath(const Vector3d& p0, const Vector3d& via, const Vector3d& p1,
                     const Vector3d& v1, double t_via, double T) {
  // Row of the d-th derivative of [1, t, ..., t^5] at t.
  auto basis = [](double t, int d) {
    Eigen::Matrix<double, 1, 6> r = Eigen::Matrix<double, 1, 6>::Zero();
    for (int k = d; k < 6; ++k) {
      double f = 1.0;
      for (int j = 0; j < d; ++j) f *= k - j;
      r[k] = f * std::pow(t, k - d);
    }
    return r;
  };
  const double T2 = T - t_via;
  Eigen::Matrix<double, 12, 12> A = Eigen::Matrix<double, 12, 12>::Zero();
  Eigen::Matrix<double, 12, 3> b = Eigen::Matrix<double, 12, 3>::Zero();
  int row = 0;
  for (int d = 0; d < 3; ++d) A.block<1, 6>(row++, 0) = basis(0.0, d);  // p0, at rest
  b.row(0) = p0.transpose();
  A.block<1, 6>(row, 0) = basis(t_via, 0);
  b.row(row++) = via.transpose();
  A.block<1, 6>(row, 6) = basis(0.0, 0);
  b.row(row++) = via.transpose();
  for (int d = 1; d <= 4; ++d) {
    A.block<1, 6>(row, 0) = basis(t_via, d);
    A.block<1, 6>(row++, 6) = -basis(0.0, d);
  }
  A.block<1, 6>(row, 6) = basis(T2, 0);
  b.row(row++) = p1.transpose();
  A.block<1, 6>(row, 6) = basis(T2, 1);
  b.row(row++) = v1.transpose();
  A.block<1, 6>(row++, 6) = basis(T2, 2);
  const Eigen::Matrix<double, 12, 3> x = A.fullPivLu().solve(b);
  ViaPath path;
  path.first.c = x.topRows<6>();
  path.second.c = x.bottomRows<6>();
  path.t_via = t_via;
  return path;
}

Matrix3d Slerp(const Matrix3d& R0, const Matrix3d& R1, double s) {
  const Eigen::Quaterniond q0(R0), q1(R1);
  return q0.slerp(s, q1).toRotationMatrix();
}

}  // namespace internal

using namespace internal;

Pose SimulatedHumanDemo::Plan::GraspFrame_W(double q) const {
  const Pose X_WL = HandlePose_W(task, q);
  Pose X_WH = Pose::Identity();
  X_WH.translation() = X_WL * grasp_H;
  const Vector3d z = knuckle_sign * (X_WL.linear() * bar_axis_H);
  // The forearm points towards the shoulder, but stays on the front's outer side (at least 30
  // degrees off the front's plane): a wrist bends so that the hand does not pass through a
  // door that has turned towards the person.
  const Vector3d n_out = X_WL.linear() * Vector3d::UnitY();
  Vector3d d_forearm = (shoulder_W - X_WH.translation()).normalized();
  constexpr double kMinOut = 0.5;  // sin 30 degrees
  if (d_forearm.dot(n_out) < kMinOut) {
    const Vector3d along = d_forearm - d_forearm.dot(n_out) * n_out;
    d_forearm =
        along.norm() < 1e-9
            ? n_out
            : Vector3d(kMinOut * n_out + std::sqrt(1.0 - kMinOut * kMinOut) * along.normalized());
  }
  const Vector3d x = -(d_forearm - d_forearm.dot(z) * z).normalized();
  X_WH.linear().col(0) = x;
  X_WH.linear().col(1) = z.cross(x);
  X_WH.linear().col(2) = z;
  return X_WH;
}

Vector3d SimulatedHumanDemo::Plan::WalkOffset(double time) const {
  if (time <= t[0] || time >= t[9]) return walk_W;
  if (time < t[1]) return walk_W * (1.0 - MinJerk((time - t[0]) / (t[1] - t[0])));
  if (time > t[8]) return walk_W * MinJerk((time - t[8]) / (t[9] - t[8]));
  return Vector3d::Zero();
}

double SimulatedHumanDemo::Plan::ObjectAt(double time) const {
  if (time <= t[4]) return q_start;
  if (time >= t[5]) return q_end;
  return q_start + (q_end - q_start) * MinJerk((time - t[4]) / (t[5] - t[4]));
}

BodyState SimulatedHumanDemo::Plan::BodyAt(double time) const {
  BodyState s;
  const Vector3d w = WalkOffset(time);
  s.offset_W = w;
  s.X_WH_other.linear() = R_rest_other;
  s.X_WH_other.translation() = rest_other_W + w;
  s.q = ObjectAt(time);
  auto phase = [&](int k) { return (time - t[k]) / (t[k + 1] - t[k]); };
  if (time < t[1] || time >= t[8]) {
    s.X_WH.linear() = R_rest;
    s.X_WH.translation() = rest_W + w;
  } else if (time < t[2]) {
    s.X_WH.linear() = Slerp(R_rest, GraspFrame_W(q_start).linear(), MinJerk(phase(1)));
    s.X_WH.translation() = reach.At(time - t[1]);
  } else if (time < t[3]) {
    s.X_WH = GraspFrame_W(q_start);
    s.X_WH.translation() = approach.At(time - t[2]);
  } else if (time <= t[6]) {
    s.X_WH = GraspFrame_W(s.q);
  } else if (time < t[7]) {
    s.X_WH = GraspFrame_W(q_end);
    s.X_WH.translation() += withdraw_W * MinJerk(phase(6));
  } else {
    const Pose X_end = GraspFrame_W(q_end);
    const double a = MinJerk(phase(7));
    s.X_WH.linear() = Slerp(X_end.linear(), R_rest, a);
    s.X_WH.translation() = (1.0 - a) * (X_end.translation() + withdraw_W) + a * rest_W;
  }
  return s;
}

}  // namespace whirl::sim
