#include "solver_phases.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>


namespace whirl::calibration::internal {
namespace {

using Eigen::Vector3d;

// The names of the unknowns, for the degeneracy message.
std::string UnknownName(int i) {
  static const char* axes[] = {"x", "y", "z"};
  if (i < 3) return std::string("X_BC rotation about B ") + axes[i];
  if (i < 6) return std::string("X_BC translation along B ") + axes[i - 3];
  if (i < 9) return std::string("X_MT rotation about M ") + axes[i - 6];
  if (i < 12) return std::string("X_MT translation along M ") + axes[i - 9];
  static const char* intr[] = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
  return std::string("intrinsic ") + intr[i - 12];
}

// The common axis (in B) of every relative rotation of the mount link, if there is one.
std::optional<Vector3d> CommonRotationAxis(const std::vector<FrameObservation>& obs) {
  std::optional<Vector3d> axis;
  for (size_t i = 1; i < obs.size(); ++i) {
    const Eigen::AngleAxisd aa(obs[i].X_BM.linear() * obs[0].X_BM.linear().transpose());
    if (aa.angle() < 0.05) continue;
    Vector3d a = aa.axis();
    if (!axis) {
      axis = a;
      continue;
    }
    if (a.dot(*axis) < 0) a = -a;
    if (std::acos(std::clamp(a.dot(*axis), -1.0, 1.0)) > 5.0 * M_PI / 180.0) return std::nullopt;
  }
  return axis;
}

}  // namespace

Eigen::MatrixXd CheckObservability(const Information& information, const SolverOptions& options,
                                   const std::vector<FrameObservation>& observations) {
  const int m = information.num_free;
  Eigen::VectorXd scale(m);
  std::vector<int> unknown_index(m);
  {
    int c = 0;
    auto push = [&](int first, int count, double s) {
      for (int j = 0; j < count; ++j) {
        unknown_index[c] = first + j;
        scale[c++] = s;
      }
    };
    push(0, 3, options.max_stddev_rad);
    push(3, 3, options.max_stddev_m);
    if (!options.fix_X_MT) {
      push(6, 3, options.max_stddev_rad);
      push(9, 3, options.max_stddev_m);
    }
    if (options.refine_intrinsics) {
      push(12, 4, 2.0);   // px
      push(16, 5, 0.02);  // distortion
    }
  }
  // In scaled units (1 = the refusal limit) the covariance of X_BC must stay below 1 in every
  // direction. A direction the data do not constrain at all (a zero eigenvalue of the information
  // matrix that moves X_BC) is unbounded; otherwise the marginal covariance of X_BC decides, and
  // the unknowns' correlated motion along its worst direction is what the message names.
  const Eigen::MatrixXd H_scaled = scale.asDiagonal() * information.H * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H_scaled);
  const double lambda_max = std::max(es.eigenvalues().maxCoeff(), 1e-300);
  Eigen::MatrixXd cov_scaled = Eigen::MatrixXd::Zero(m, m);
  std::optional<Eigen::VectorXd> weak_direction;
  double weak_sigma = std::numeric_limits<double>::infinity();
  for (int e = 0; e < m; ++e) {
    const double lambda = es.eigenvalues()[e];
    const Eigen::VectorXd v = es.eigenvectors().col(e);
    if (lambda < 1e-10 * lambda_max) {
      if (v.head<6>().norm() > 0.01 && !weak_direction) weak_direction = v;
      continue;
    }
    cov_scaled += v * v.transpose() / lambda;
  }
  if (!weak_direction) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> marginal(cov_scaled.topLeftCorner(6, 6));
    const double mu = marginal.eigenvalues()[5];
    if (mu > 1.0) {
      const Eigen::VectorXd u = marginal.eigenvectors().col(5);
      weak_direction = cov_scaled.leftCols(6) * u / std::sqrt(mu);
      weak_sigma = std::sqrt(mu);
    }
  }
  if (weak_direction) {
    std::ostringstream msg;
    msg << std::fixed << std::setprecision(2)
        << "degenerate motion: the data leave X_BC undetermined along one combination of the "
           "unknowns (1σ ";
    if (std::isinf(weak_sigma)) {
      msg << "unbounded";
    } else {
      msg << weak_sigma << "x the limit of " << options.max_stddev_m * 1e3 << " mm / "
          << options.max_stddev_rad * 180 / M_PI << " deg";
    }
    msg << "):";
    // In physical units (m, rad), normalised.
    Eigen::VectorXd physical = scale.asDiagonal() * (*weak_direction);
    physical /= physical.norm();
    for (int j = 0; j < m; ++j) {
      if (std::abs(physical[j]) >= 0.25) {
        msg << "\n  " << std::showpos << physical[j] << std::noshowpos << " "
            << UnknownName(unknown_index[j]);
      }
    }
    if (const auto axis = CommonRotationAxis(observations)) {
      msg << "\nEvery pose rotates the tag's mount link about the same axis (B [" << axis->x()
          << ", " << axis->y() << ", " << axis->z()
          << "]), so translation along that axis trades between X_BC and X_MT.";
    }
    msg << "\nTo determine it, add any of: poses with wrist pitch and roll (dex wrist); depth "
           "frames that see the floor (a \"depth\" entry per sample in samples.jsonl); a measured "
           "mount offset (X_MT_prior with stddev_m and stddev_rad in tag.yaml); or more poses "
           "spread over the lift, arm and base range.";
    bool intrinsics_involved = false;
    for (int j = 0; j < m; ++j) intrinsics_involved |= unknown_index[j] >= 12 && std::abs(physical[j]) >= 0.25;
    if (intrinsics_involved) {
      msg << "\nThe intrinsics are part of it: calibrate the lens with a checkerboard and solve "
             "without --refine-intrinsics.";
    }
    throw DegenerateMotionError(msg.str());
  }

  return scale.asDiagonal() * cov_scaled * scale.asDiagonal();
}

}  // namespace whirl::calibration::internal
