#include "solver_phases.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <vector>

#include <Eigen/SVD>


namespace whirl::calibration::internal {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// ---- Closed-form initialisation: A_i X = Y B_i with A_i = X_BM_i, B_i = X_CT_i, X = X_MT,
// Y = X_BC, linear in the 24 entries of X and Y (Kronecker-product formulation, cf. Shah 2013).
// Minimum-norm least squares leaves any undetermined direction at zero; the bundle adjustment and
// the degeneracy analysis deal with it. -------------------------------------------------------

namespace {

Eigen::VectorXd MinNormSolve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(1e-7);
  return svd.solve(b);
}

}  // namespace

InitialEstimate LinearInit(const std::vector<FrameObservation>& obs,
                           const std::vector<Pose>& X_CT, const std::optional<MountPrior>& prior,
                           const std::vector<double>& floor_heights, const Matrix3d* fixed_R_MT,
                           const Matrix3d* fixed_R_BC) {
  const int n = static_cast<int>(obs.size());
  InitialEstimate est;
  Matrix3d R_X, R_Y;
  if (fixed_R_MT == nullptr) {
    const int rows = 12 * n + (prior ? 12 : 0);
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, 24);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(rows);
    const Matrix3d I = Matrix3d::Identity();
    for (int i = 0; i < n; ++i) {
      const Matrix3d R_A = obs[i].X_BM.linear();
      const Vector3d t_A = obs[i].X_BM.translation();
      const Matrix3d R_B = X_CT[i].linear();
      const Vector3d t_B = X_CT[i].translation();
      const int r = 12 * i;
      // vec(R_A R_X) = (I (x) R_A) vec(R_X); vec(R_Y R_B) = (R_B^T (x) I) vec(R_Y).
      for (int bi = 0; bi < 3; ++bi) {
        for (int bj = 0; bj < 3; ++bj) {
          A.block<3, 3>(r + 3 * bi, 3 * bj) = I(bi, bj) * R_A;
          A.block<3, 3>(r + 3 * bi, 12 + 3 * bj) = -R_B(bj, bi) * I;
        }
      }
      // R_A t_X - R_Y t_B - t_Y = -t_A.
      A.block<3, 3>(r + 9, 9) = R_A;
      for (int j = 0; j < 3; ++j) A.block<3, 3>(r + 9, 12 + 3 * j) = -t_B[j] * I;
      A.block<3, 3>(r + 9, 21) = -I;
      b.segment<3>(r + 9) = -t_A;
    }
    if (prior) {
      const int r = 12 * n;
      const double wr = 0.02 / prior->stddev_rad, wt = 0.02 / prior->stddev_m;
      A.block<9, 9>(r, 0) = wr * Eigen::Matrix<double, 9, 9>::Identity();
      b.segment<9>(r) = wr * Eigen::Map<const Eigen::Matrix<double, 9, 1>>(
                                 Matrix3d(prior->X_MT.linear()).data());
      A.block<3, 3>(r + 9, 9) = wt * I;
      b.segment<3>(r + 9) = wt * prior->X_MT.translation();
    }
    const Eigen::VectorXd x = MinNormSolve(A, b);
    R_X = NearestRotation(Eigen::Map<const Matrix3d>(x.data()));
    R_Y = NearestRotation(Eigen::Map<const Matrix3d>(x.data() + 12));
  } else {
    R_X = *fixed_R_MT;
    R_Y = *fixed_R_BC;
  }
  // Translations with the rotations fixed: R_A t_X - t_Y = R_Y t_B - t_A, plus the prior and the
  // floor (t_BC.z = camera height).
  const int rows = 3 * n + (prior ? 3 : 0) + (floor_heights.empty() ? 0 : 1);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, 6);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(rows);
  for (int i = 0; i < n; ++i) {
    A.block<3, 3>(3 * i, 0) = obs[i].X_BM.linear();
    A.block<3, 3>(3 * i, 3) = -Matrix3d::Identity();
    b.segment<3>(3 * i) = R_Y * X_CT[i].translation() - obs[i].X_BM.translation();
  }
  int r = 3 * n;
  if (prior) {
    const double wt = 0.02 / prior->stddev_m;
    A.block<3, 3>(r, 0) = wt * Matrix3d::Identity();
    b.segment<3>(r) = wt * prior->X_MT.translation();
    r += 3;
  }
  if (!floor_heights.empty()) {
    const double h = std::accumulate(floor_heights.begin(), floor_heights.end(), 0.0) /
                     static_cast<double>(floor_heights.size());
    A(r, 5) = 10.0;
    b(r) = 10.0 * h;
  }
  const Eigen::VectorXd t = MinNormSolve(A, b);
  est.X_MT.linear() = R_X;
  est.X_MT.translation() = t.head<3>();
  est.X_BC.linear() = R_Y;
  est.X_BC.translation() = t.tail<3>();
  return est;
}

namespace {

// The closed form on the frames `keep` selects.
InitialEstimate SubsetInit(const std::vector<FrameObservation>& observations,
                           const std::vector<Pose>& X_CT, const std::vector<bool>& keep,
                           const TagConfig& tag, const std::vector<double>& floor_heights,
                           const Matrix3d* R_MT, const Matrix3d* R_BC) {
  std::vector<FrameObservation> obs;
  std::vector<Pose> poses;
  for (std::size_t i = 0; i < observations.size(); ++i) {
    if (!keep[i]) continue;
    obs.push_back(observations[i]);
    poses.push_back(X_CT[i]);
  }
  return LinearInit(obs, poses, tag.X_MT_prior, floor_heights, R_MT, R_BC);
}

}  // namespace

Initialisation Initialise(const std::vector<FrameObservation>& observations, const TagConfig& tag,
                          const SolverOptions& options) {
  const int n = static_cast<int>(observations.size());
  Initialisation out;
  out.X_CT.resize(n);
  for (int i = 0; i < n; ++i) out.X_CT[i] = observations[i].X_CT.X_CT;
  out.use.assign(n, true);
  std::vector<bool>& init_use = out.use;
  InitialEstimate& init = out.estimate;
  if (options.initial_X_BC) {
    init.X_BC = *options.initial_X_BC;
    init.X_MT = *options.initial_X_MT;
    return out;
  }
  // Planar PnP can return the mirror solution of a small, distant tag while fitting the corners
  // better than the true one. Start from the frames where it is unambiguous, then let the
  // robot's poses pick each frame's solution, and leave out of the closed form any frame still
  // more than 20 degrees from the prediction.
  for (int i = 0; i < n; ++i) init_use[i] = !observations[i].X_CT.ambiguous;
  if (std::count(init_use.begin(), init_use.end(), true) < 4) init_use.assign(n, true);
  init = SubsetInit(observations, out.X_CT, init_use, tag, {}, nullptr, nullptr);
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < n; ++i) {
      const Pose predicted = init.X_BC.inverse() * observations[i].X_BM * init.X_MT;
      const auto& est = observations[i].X_CT;
      const double e0 = RotationAngleBetween(predicted.linear(), est.X_CT.linear());
      const double e1 = RotationAngleBetween(predicted.linear(), est.X_CT_alternative.linear());
      out.X_CT[i] = e1 < e0 ? est.X_CT_alternative : est.X_CT;
      init_use[i] = std::min(e0, e1) < 20.0 * M_PI / 180.0;
    }
    if (std::count(init_use.begin(), init_use.end(), true) < 4) init_use.assign(n, true);
    init = SubsetInit(observations, out.X_CT, init_use, tag, {}, nullptr, nullptr);
  }
  return out;
}

InitialEstimate WithFloorHeight(const Initialisation& init,
                                const std::vector<FrameObservation>& observations,
                                const TagConfig& tag, const std::vector<double>& floor_heights) {
  const Matrix3d R_MT = init.estimate.X_MT.linear(), R_BC = init.estimate.X_BC.linear();
  return SubsetInit(observations, init.X_CT, init.use, tag, floor_heights, &R_MT, &R_BC);
}

}  // namespace whirl::calibration::internal
