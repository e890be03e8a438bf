#include "phases.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "whirl/calibration/camera_to_base.h"

namespace whirl::prior::internal {
namespace {

using Eigen::Vector3d;

double WrapAngle(double angle, double min) {
  const double two_pi = 2.0 * M_PI;
  return angle - two_pi * std::floor((angle - min) / two_pi);
}

// The gripper's pointing direction, and its closing (c0) and up (u0) directions at roll 0, for
// a yaw and pitch (docs/notation.md: neutral along −y of B, fingers horizontal; on the Stretch the yaw
// turns about +z and positive pitch raises the fingertips).
struct GripperAxes {
  Vector3d pointing, closing, up;
};
GripperAxes AxesAt(double yaw, double pitch) {
  const double sy = std::sin(yaw), cy = std::cos(yaw), sp = std::sin(pitch), cp = std::cos(pitch);
  return {Vector3d(sy * cp, -cy * cp, sp), Vector3d(cy, sy, 0.0), Vector3d(-sy * sp, cy * sp, cp)};
}

}  // namespace

void SetOrientation(const std::vector<Vector3d>& p_B, const LiftedTrack& lifted,
                    const HandDetection* hand_at_interaction, int interaction,
                    const calibration::CameraModel& camera, const Pose& X_BC,
                    const PriorOptions& options, HumanPrior& prior) {
  int far = -1;
  double far_distance = 0.0;
  for (int i = interaction - 1; i >= std::max(0, interaction - options.approach_max_frames); --i) {
    if (!p_B[i].allFinite()) continue;
    const double d = (prior.h_interaction_B - p_B[i]).norm();
    if (d > far_distance) {
      far = i;
      far_distance = d;
    }
    if (d >= options.approach_distance_m) break;
  }
  if (far >= 0 && far_distance >= options.min_approach_m) {
    // The principal direction of the track from `far` to the contact (a least-squares line
    // through every position, not only the two ends: each is noisy by a few mm), pointing
    // towards the contact.
    std::vector<Vector3d> points;
    for (int i = far; i <= interaction; ++i) {
      if (p_B[i].allFinite()) points.push_back(p_B[i]);
    }
    Vector3d mean = Vector3d::Zero();
    for (const Vector3d& q : points) mean += q;
    mean /= static_cast<double>(points.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Vector3d& q : points) scatter += (q - mean) * (q - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    Vector3d d = eig.eigenvectors().col(2);  // the largest eigenvalue's
    const Vector3d chord = prior.h_interaction_B - p_B[far];
    if (d.dot(chord) < 0) d = -d;
    prior.approach_B = d.normalized();
    prior.approach_from_track = true;
  }
  prior.orientation_from = prior.approach_from_track ? "approach" : "neutral";
  Vector3d d = prior.approach_B;
  if (options.orientation_from_surface && !lifted.depth_at_interaction.empty()) {
    const HandDetection* h = hand_at_interaction;
    const std::optional<SurfaceFit> fit =
        FitSurfaceAround(lifted.depth_at_interaction, camera, X_BC, prior.h_interaction_B,
                         h != nullptr ? h->bbox_px : std::array<double, 4>{0, 0, 0, 0},
                         prior.approach_B, options);
    if (fit) {
      prior.surface_normal_B = fit->normal_B;
      prior.surface_inliers = fit->inliers;
      const double tilt = std::asin(std::clamp(std::abs(fit->normal_B.z()), 0.0, 1.0));
      const double facing = std::abs(fit->normal_B.dot(prior.approach_B));
      if (fit->inliers >= options.surface_min_inliers && tilt <= options.surface_max_tilt_rad &&
          facing >= std::cos(options.surface_max_from_approach_rad)) {
        d = -fit->normal_B;
        prior.orientation_from = "surface";
      }
    }
  }
  prior.yaw_rad = WrapAngle(std::atan2(d.x(), -d.y()), options.yaw_min_rad);
  prior.pitch_rad = std::asin(std::clamp(d.z(), -1.0, 1.0));
}

void SetRoll(const std::vector<const HandDetection*>& hand_of, const Run& segment,
             const Pose& X_BC, HumanPrior& prior) {
  const Eigen::Matrix3d R_BC = X_BC.linear();
  const int i0 = segment.begin, i1 = segment.end;
  // The knuckle line (MANO's z axis, assumed) is the axis of a grasped handle; the gripper's
  // fingers close across it. At roll 0 they close horizontally (c0), around a handle along u0;
  // the roll turns u0 onto the knuckle line about the pointing direction. A two-finger gripper
  // is the same turned by π, so rolls are averaged as doubled angles.
  const GripperAxes g = AxesAt(prior.yaw_rad, prior.pitch_rad);
  double sum_sin = 0.0, sum_cos = 0.0;
  int used = 0;
  for (int i = i0; i <= i1; ++i) {
    const HandDetection* h = hand_of[i];
    if (h == nullptr || !h->wrist_axis_angle_C) continue;
    const Vector3d k_B =
        R_BC * RotationExp(*h->wrist_axis_angle_C) * Vector3d::UnitZ();
    const Vector3d k_perp = k_B - k_B.dot(g.pointing) * g.pointing;
    // A knuckle line within ~15 degrees of the pointing direction says nothing about the roll.
    if (k_perp.norm() < 0.25) continue;
    const double roll = std::atan2(-k_perp.dot(g.closing), k_perp.dot(g.up));
    sum_sin += std::sin(2.0 * roll);
    sum_cos += std::cos(2.0 * roll);
    ++used;
  }
  if (used > 0 && std::hypot(sum_sin, sum_cos) > 1e-9) {
    prior.roll_rad = 0.5 * std::atan2(sum_sin, sum_cos);
    prior.roll_from_wrist = true;
  }
}

void SetGrasp(const std::vector<const HandDetection*>& hand_of, const Run& segment,
              const PriorOptions& options, HumanPrior& prior) {
  const int i0 = segment.begin, i1 = segment.end;
  int detected = 0, contact = 0;
  for (int i = i0; i <= i1; ++i) {
    if (hand_of[i] == nullptr) continue;
    ++detected;
    if (IsObjectContact(hand_of[i]->state)) ++contact;
  }
  prior.grasp_contact_fraction = detected > 0 ? static_cast<double>(contact) / detected : 0.0;
  prior.grasp = detected > 0 && prior.grasp_contact_fraction >= options.grasp_fraction;
}

twin::Psi PackPsi(const HumanPrior& prior) {
  twin::Psi psi;
  const Vector3d& a = prior.h_interaction_B;
  const Vector3d& m = prior.h_mid_B;
  const Vector3d& e = prior.h_end_B;
  psi.v = {a.x(),
                 a.y(),
                 a.z(),
                 m.x(),
                 m.y(),
                 m.z(),
                 e.x(),
                 e.y(),
                 e.z(),
                 prior.yaw_rad,
                 prior.pitch_rad,
                 prior.roll_rad,
                 prior.grasp ? 1.0 : 0.0};
  return psi;
}

}  // namespace whirl::prior::internal
