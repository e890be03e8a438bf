#pragma once
/// @file The action Ψ (docs/notation.md): 13 numbers in the base frame B. Ψ has this one type
/// from the prior (prior/prior.h) through the screen to the experiment's record
/// (learner/experiment_store.h); its size is kPsiSize, and every file's list of 13 numbers is
/// read by Psi::FromVector.
///   0-2   w_interaction: where the grasp centre first touches the object (m)
///   3-5   w_mid: a waypoint of the interaction (m)
///   6-8   w_end: where the interaction ends (m)
///   9-11  the gripper's yaw, pitch, roll relative to its neutral orientation (pointing along -y of
///         B, fingers horizontal); on a Stretch, the wrist joints' angles (rad)
///   12    gripper: in [0, 1], >= 0.5 means closed during the interaction
/// A residual ΔΨ has the same layout.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

namespace whirl::twin {

inline constexpr int kPsiSize = 13;

/// 13 numbers in Ψ's layout that are not a Ψ: a residual ΔΨ in the learner's scaled units, and
/// the scale itself.
using PsiArray = std::array<double, kPsiSize>;

struct Psi {
  PsiArray v{};

  Eigen::Vector3d w_interaction() const { return {v[0], v[1], v[2]}; }
  Eigen::Vector3d w_mid() const { return {v[3], v[4], v[5]}; }
  Eigen::Vector3d w_end() const { return {v[6], v[7], v[8]}; }
  double yaw_rad() const { return v[9]; }
  double pitch_rad() const { return v[10]; }
  double roll_rad() const { return v[11]; }
  bool gripper_closed() const { return v[12] >= 0.5; }

  /// Ψ from 13 numbers; throws std::invalid_argument naming `where` for a wrong count or a
  /// non-finite number.
  static Psi FromVector(const std::vector<double>& numbers, const std::string& where);
  /// Ψ from a JSON list of 13 numbers (samples.jsonl, record.jsonl); throws
  /// std::invalid_argument naming `where` for anything else (FromVector's rules).
  static Psi FromJson(const nlohmann::json& list, const std::string& where);
  Psi operator+(const Psi& delta) const;
  /// Ψ + residual · scale, index by index: a residual in scaled units applied.
  Psi PlusScaled(const PsiArray& residual, const PsiArray& scale) const;
};

/// The learner's per-index units for residuals (docs/notation.md: 0.05 m, 0.3 rad, 0.5).
PsiArray DefaultPsiScale();

}  // namespace whirl::twin
