#include "whirl/calibration/camera_to_base.h"

#include "whirl/common/file_io.h"
#include "whirl/common/statistics.h"
#include "whirl/common/yaml_file.h"

#include <algorithm>
#include <iomanip>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "yaml_util.h"

namespace whirl::calibration {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

// ---- Residuals. Rotations are R = Exp(w) R0 with R0 fixed while a problem is solved, so w is a
// left perturbation (about the axes of the parent frame) and the covariance of w is in radians. --

struct ReprojectionCost {
  ReprojectionCost(const Matrix3d& R0_BC, const Matrix3d& R0_MT, const Pose& X_BM,
                   const Vector3d& p_TQ, const Vector2d& observed_px, double inv_sigma)
      : R0_BC(R0_BC), q_M(R0_MT * p_TQ), X_BM(X_BM), observed(observed_px), inv_sigma(inv_sigma) {}

  template <typename T>
  bool operator()(const T* w_BC, const T* t_BC, const T* w_MT, const T* t_MT, const T* intrinsics,
                  T* residual) const {
    const T q[3] = {T(q_M.x()), T(q_M.y()), T(q_M.z())};
    T q_rot[3];
    ceres::AngleAxisRotatePoint(w_MT, q, q_rot);
    T p_MQ[3] = {q_rot[0] + t_MT[0], q_rot[1] + t_MT[1], q_rot[2] + t_MT[2]};
    T d[3];
    for (int i = 0; i < 3; ++i) {
      d[i] = T(X_BM.linear()(i, 0)) * p_MQ[0] + T(X_BM.linear()(i, 1)) * p_MQ[1] +
             T(X_BM.linear()(i, 2)) * p_MQ[2] + T(X_BM.translation()[i]) - t_BC[i];
    }
    const T minus_w[3] = {-w_BC[0], -w_BC[1], -w_BC[2]};
    T e[3];
    ceres::AngleAxisRotatePoint(minus_w, d, e);
    T p_CQ[3];
    for (int i = 0; i < 3; ++i) {
      p_CQ[i] = T(R0_BC(0, i)) * e[0] + T(R0_BC(1, i)) * e[1] + T(R0_BC(2, i)) * e[2];
    }
    T uv[2];
    if (!ProjectWithIntrinsics(intrinsics, p_CQ, uv)) return false;
    residual[0] = (uv[0] - T(observed.x())) * T(inv_sigma);
    residual[1] = (uv[1] - T(observed.y())) * T(inv_sigma);
    return true;
  }

  Matrix3d R0_BC;
  Vector3d q_M;
  Pose X_BM;
  Vector2d observed;
  double inv_sigma;
};

// The floor plane n_C . p + d = 0 seen in C must be z = 0 in B: its normal maps to +z of B (two
// tilt residuals) and the camera stands d above it (one height residual).
struct FloorPlaneCost {
  FloorPlaneCost(const Matrix3d& R0_BC, const Vector3d& n_C, double d_m, double sigma_tilt_rad,
                 double sigma_height_m)
      : n0(R0_BC * n_C), d(d_m), sigma_tilt(sigma_tilt_rad), sigma_height(sigma_height_m) {}
  template <typename T>
  bool operator()(const T* w_BC, const T* t_BC, T* residual) const {
    const T n[3] = {T(n0.x()), T(n0.y()), T(n0.z())};
    T n_B[3];
    ceres::AngleAxisRotatePoint(w_BC, n, n_B);
    residual[0] = n_B[0] / T(sigma_tilt);
    residual[1] = n_B[1] / T(sigma_tilt);
    residual[2] = (t_BC[2] - T(d)) / T(sigma_height);
    return true;
  }
  Vector3d n0;
  double d, sigma_tilt, sigma_height;
};

// Prior on X_MT, linearised about R0_MT (exact for the small offsets a prior describes).
struct MountPriorCost {
  MountPriorCost(const Vector3d& w_prior, const Vector3d& t_prior, double sigma_rad, double sigma_m)
      : w_prior(w_prior), t_prior(t_prior), sigma_rad(sigma_rad), sigma_m(sigma_m) {}
  template <typename T>
  bool operator()(const T* w_MT, const T* t_MT, T* residual) const {
    for (int i = 0; i < 3; ++i) {
      residual[i] = (w_MT[i] - T(w_prior[i])) / T(sigma_rad);
      residual[3 + i] = (t_MT[i] - T(t_prior[i])) / T(sigma_m);
    }
    return true;
  }
  Vector3d w_prior, t_prior;
  double sigma_rad, sigma_m;
};

// Prior on the intrinsics when they are refined: the camera_info values, with the 1σ of a
// factory calibration (SolverOptions::intrinsics_prior_*).
struct IntrinsicsPriorCost {
  IntrinsicsPriorCost(const std::array<double, kNumIntrinsics>& prior,
                      const std::array<double, kNumIntrinsics>& sigma)
      : prior(prior), sigma(sigma) {}
  template <typename T>
  bool operator()(const T* intrinsics, T* residual) const {
    for (int i = 0; i < kNumIntrinsics; ++i) {
      residual[i] = (intrinsics[i] - T(prior[i])) / T(sigma[i]);
    }
    return true;
  }
  std::array<double, kNumIntrinsics> prior, sigma;
};

// ---- Closed-form initialisation: A_i X = Y B_i with A_i = X_BM_i, B_i = X_CT_i, X = X_MT,
// Y = X_BC, linear in the 24 entries of X and Y (Kronecker-product formulation, cf. Shah 2013).
// Minimum-norm least squares leaves any undetermined direction at zero; the bundle adjustment and
// the degeneracy analysis deal with it. -------------------------------------------------------

struct InitialEstimate {
  Pose X_MT = Pose::Identity();
  Pose X_BC = Pose::Identity();
};

Eigen::VectorXd MinNormSolve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(1e-7);
  return svd.solve(b);
}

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

// ---- Names of the unknowns, for the degeneracy message -----------------------------------------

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

bool SolverOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(huber_sigmas > 0)) return fail("huber_sigmas must be positive");
  if (!(outlier_frame_rms_px > 0)) return fail("outlier_frame_rms_px must be positive");
  if (!(outlier_factor > 1)) return fail("outlier_factor must exceed 1");
  if (!(max_stddev_m > 0) || !(max_stddev_rad > 0)) return fail("max_stddev_* must be positive");
  if (min_frames < 3) return fail("min_frames must be at least 3");
  if (fix_X_MT && !initial_X_MT) return fail("fix_X_MT needs initial_X_MT");
  if (!(intrinsics_prior_focal_fraction > 0) || !(intrinsics_prior_centre_px > 0) ||
      !(intrinsics_prior_distortion > 0)) {
    return fail("intrinsics_prior_* must be positive");
  }
  if (floor.stride_px < 1 || floor.min_inliers < 3 || floor.max_points < 1 ||
      !(floor.max_range_m > 0) || !(floor.max_tilt_rad > 0) || !(floor.systematic_height_m > 0) ||
      !(floor.systematic_tilt_rad > 0) || !(floor.noise.subpixel_px > 0) ||
      !(floor.noise.baseline_m > 0)) {
    return fail("floor options must be positive (stride_px >= 1, min_inliers >= 3)");
  }
  if (initial_X_BC.has_value() != initial_X_MT.has_value()) {
    return fail("initial_X_BC and initial_X_MT go together");
  }
  return true;
}

SolverOptions LoadSolverOptionsYaml(const std::filesystem::path& path) {
  const YAML::Node root = internal::LoadYamlFile(path);
  const std::string file = path.string();
  SolverOptions o;
  const YamlFields r(file);
  auto number = [&](const YAML::Node& node, const std::string& key) { return r.Number(node, key); };
  auto integer = [&](const YAML::Node& node, const std::string& key) { return r.Integer(node, key); };
  auto boolean = [&](const YAML::Node& node, const std::string& key) { return r.Bool(node, key); };
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (key == "huber_sigmas") o.huber_sigmas = number(v, key);
    else if (key == "outlier_frame_rms_px") o.outlier_frame_rms_px = number(v, key);
    else if (key == "outlier_factor") o.outlier_factor = number(v, key);
    else if (key == "refine_intrinsics") o.refine_intrinsics = boolean(v, key);
    else if (key == "intrinsics_prior_focal_fraction") o.intrinsics_prior_focal_fraction = number(v, key);
    else if (key == "intrinsics_prior_centre_px") o.intrinsics_prior_centre_px = number(v, key);
    else if (key == "intrinsics_prior_distortion") o.intrinsics_prior_distortion = number(v, key);
    else if (key == "use_floor") o.use_floor = boolean(v, key);
    else if (key == "max_stddev_m") o.max_stddev_m = number(v, key);
    else if (key == "max_stddev_rad") o.max_stddev_rad = number(v, key);
    else if (key == "min_frames") o.min_frames = integer(v, key);
    else if (key == "floor") {
      r.RequireMap(v, key);
      for (const auto& f : v) {
        const std::string fk = f.first.as<std::string>();
        const std::string full = "floor." + fk;
        if (fk == "stride_px") o.floor.stride_px = integer(f.second, full);
        else if (fk == "max_tilt_rad") o.floor.max_tilt_rad = number(f.second, full);
        else if (fk == "min_inliers") o.floor.min_inliers = integer(f.second, full);
        else if (fk == "max_points") o.floor.max_points = integer(f.second, full);
        else if (fk == "max_range_m") o.floor.max_range_m = number(f.second, full);
        else if (fk == "systematic_height_m") o.floor.systematic_height_m = number(f.second, full);
        else if (fk == "systematic_tilt_rad") o.floor.systematic_tilt_rad = number(f.second, full);
        else if (fk == "depth_subpixel_px") o.floor.noise.subpixel_px = number(f.second, full);
        else if (fk == "depth_baseline_m") o.floor.noise.baseline_m = number(f.second, full);
        else r.Unknown(full);
      }
    } else {
      r.Unknown(key);
    }
  }
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(file + ": " + why);
  return o;
}

CalibrationResult SolveCameraToBase(const CameraModel& camera, const TagConfig& tag,
                                    const std::vector<FrameObservation>& observations,
                                    const std::vector<FrameReport>& rejected,
                                    const SolverOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("solver options: " + why);
  if (!camera.IsValid(&why)) throw std::invalid_argument("camera: " + why);
  const int n = static_cast<int>(observations.size());
  auto too_few = [&](int usable) {
    std::ostringstream msg;
    msg << "too few usable frames: " << usable << " of " << (n + static_cast<int>(rejected.size()))
        << " samples show tag " << tag.id << " consistently (need at least " << options.min_frames
        << ")";
    for (const auto& r : rejected) msg << "\n  " << r.image << ": " << r.reason;
    return std::invalid_argument(msg.str());
  };
  if (n < options.min_frames) throw too_few(n);

  const auto corners_T = TagCornersInT(tag.size_m);

  // ---- Initial estimate ----
  std::vector<Pose> X_CT(n);
  for (int i = 0; i < n; ++i) X_CT[i] = observations[i].X_CT.X_CT;
  std::vector<bool> init_use(n, true);
  auto subset_init = [&](const std::vector<bool>& keep, const std::vector<double>& floor_heights,
                         const Matrix3d* R_MT, const Matrix3d* R_BC) {
    std::vector<FrameObservation> obs;
    std::vector<Pose> poses;
    for (int i = 0; i < n; ++i) {
      if (!keep[i]) continue;
      obs.push_back(observations[i]);
      poses.push_back(X_CT[i]);
    }
    return LinearInit(obs, poses, tag.X_MT_prior, floor_heights, R_MT, R_BC);
  };
  InitialEstimate init;
  if (options.initial_X_BC) {
    init.X_BC = *options.initial_X_BC;
    init.X_MT = *options.initial_X_MT;
  } else {
    // Planar PnP can return the mirror solution of a small, distant tag while fitting the corners
    // better than the true one. Start from the frames where it is unambiguous, then let the
    // robot's poses pick each frame's solution, and leave out of the closed form any frame still
    // more than 20 degrees from the prediction.
    for (int i = 0; i < n; ++i) init_use[i] = !observations[i].X_CT.ambiguous;
    if (std::count(init_use.begin(), init_use.end(), true) < 4) init_use.assign(n, true);
    init = subset_init(init_use, {}, nullptr, nullptr);
    for (int pass = 0; pass < 2; ++pass) {
      for (int i = 0; i < n; ++i) {
        const Pose predicted = init.X_BC.inverse() * observations[i].X_BM * init.X_MT;
        const auto& est = observations[i].X_CT;
        const double e0 = RotationAngleBetween(predicted.linear(), est.X_CT.linear());
        const double e1 = RotationAngleBetween(predicted.linear(), est.X_CT_alternative.linear());
        X_CT[i] = e1 < e0 ? est.X_CT_alternative : est.X_CT;
        init_use[i] = std::min(e0, e1) < 20.0 * M_PI / 180.0;
      }
      if (std::count(init_use.begin(), init_use.end(), true) < 4) init_use.assign(n, true);
      init = subset_init(init_use, {}, nullptr, nullptr);
    }
  }

  // ---- Floor, once the rotation of the camera is known ----
  std::vector<std::vector<Vector3d>> floor_points(n);
  std::vector<double> floor_heights;
  std::vector<Vector3d> floor_normals;
  if (options.use_floor) {
    const Vector3d up_C = init.X_BC.linear().transpose() * Vector3d::UnitZ();
    for (int i = 0; i < n; ++i) {
      if (observations[i].depth.empty()) continue;
      const auto floor = FindFloor(camera, observations[i].depth, observations[i].depth_m_per_unit,
                                   up_C, options.floor, 1000 + observations[i].sample_index);
      if (!floor) continue;
      floor_points[i] = floor->points_C;
      floor_heights.push_back(floor->d_m);
      floor_normals.push_back(floor->n_C);
    }
    if (!floor_heights.empty() && !options.initial_X_BC) {
      const Matrix3d R_MT = init.X_MT.linear(), R_BC = init.X_BC.linear();
      init = subset_init(init_use, floor_heights, &R_MT, &R_BC);
    }
  }

  // One floor measurement for the whole dataset: the camera does not move, so every frame sees the
  // same floor; the frames' scatter gives the random part, the options the systematic part.
  struct FloorMeasurement {
    Vector3d n_C;
    double d_m;
    double sigma_tilt_rad, sigma_height_m;
  };
  std::optional<FloorMeasurement> floor;
  if (!floor_heights.empty()) {
    const int k = static_cast<int>(floor_heights.size());
    Vector3d n_sum = Vector3d::Zero();
    double d_sum = 0;
    for (int i = 0; i < k; ++i) {
      n_sum += floor_normals[i];
      d_sum += floor_heights[i];
    }
    const Vector3d n_mean = n_sum.normalized();
    const double d_mean = d_sum / k;
    double var_tilt = 0, var_d = 0;
    for (int i = 0; i < k; ++i) {
      var_tilt += (floor_normals[i] - n_mean).squaredNorm() / 2.0;
      var_d += (floor_heights[i] - d_mean) * (floor_heights[i] - d_mean);
    }
    const double stat_tilt = k > 1 ? std::sqrt(var_tilt / (k - 1) / k) : 0.01;
    const double stat_d = k > 1 ? std::sqrt(var_d / (k - 1) / k) : 0.01;
    floor = FloorMeasurement{n_mean, d_mean,
                             std::hypot(stat_tilt, options.floor.systematic_tilt_rad),
                             std::hypot(stat_d, options.floor.systematic_height_m)};
  }

  // ---- Bundle adjustment ----
  Pose X_BC = init.X_BC, X_MT = init.X_MT;
  CameraModel cam = camera;
  std::vector<bool> used(n, true);
  std::vector<std::string> reasons(n);
  double sigma_px = 0.5;     // prior guess of the corner noise, re-estimated below

  struct Solved {
    Eigen::MatrixXd H;  // information matrix of the free unknowns, at the solution
    int num_free = 0;
  };
  auto solve = [&](bool want_information) {
    double w_BC[3] = {0, 0, 0}, t_BC[3], w_MT[3] = {0, 0, 0}, t_MT[3];
    auto intr = cam.Intrinsics();
    for (int i = 0; i < 3; ++i) {
      t_BC[i] = X_BC.translation()[i];
      t_MT[i] = X_MT.translation()[i];
    }
    const Matrix3d R0_BC = X_BC.linear(), R0_MT = X_MT.linear();
    ceres::Problem::Options problem_options;
    ceres::Problem problem(problem_options);
    problem.AddParameterBlock(w_BC, 3);
    problem.AddParameterBlock(t_BC, 3);
    problem.AddParameterBlock(w_MT, 3);
    problem.AddParameterBlock(t_MT, 3);
    problem.AddParameterBlock(intr.data(), kNumIntrinsics);
    for (int i = 0; i < n; ++i) {
      if (!used[i]) continue;
      for (int k = 0; k < 4; ++k) {
        auto* cost = new ceres::AutoDiffCostFunction<ReprojectionCost, 2, 3, 3, 3, 3, kNumIntrinsics>(
            new ReprojectionCost(R0_BC, R0_MT, observations[i].X_BM, corners_T[k],
                                 observations[i].corners_px[k], 1.0 / sigma_px));
        problem.AddResidualBlock(cost, new ceres::HuberLoss(options.huber_sigmas), w_BC, t_BC,
                                 w_MT, t_MT, intr.data());
      }
    }
    if (floor) {
      auto* cost = new ceres::AutoDiffCostFunction<FloorPlaneCost, 3, 3, 3>(new FloorPlaneCost(
          R0_BC, floor->n_C, floor->d_m, floor->sigma_tilt_rad, floor->sigma_height_m));
      problem.AddResidualBlock(cost, nullptr, w_BC, t_BC);
    }
    if (tag.X_MT_prior && !options.fix_X_MT) {
      const Vector3d w_prior = RotationLog(tag.X_MT_prior->X_MT.linear() * R0_MT.transpose());
      auto* cost = new ceres::AutoDiffCostFunction<MountPriorCost, 6, 3, 3>(new MountPriorCost(
          w_prior, tag.X_MT_prior->X_MT.translation(), tag.X_MT_prior->stddev_rad,
          tag.X_MT_prior->stddev_m));
      problem.AddResidualBlock(cost, nullptr, w_MT, t_MT);
    }
    if (options.refine_intrinsics) {
      const double f = camera.fx_px;
      const double sf = options.intrinsics_prior_focal_fraction * f;
      const double sc = options.intrinsics_prior_centre_px;
      const double sd = options.intrinsics_prior_distortion;
      auto* cost = new ceres::AutoDiffCostFunction<IntrinsicsPriorCost, kNumIntrinsics, kNumIntrinsics>(
          new IntrinsicsPriorCost(camera.Intrinsics(), {sf, sf, sc, sc, sd, sd, sd / 10, sd / 10, sd}));
      problem.AddResidualBlock(cost, nullptr, intr.data());
    } else {
      problem.SetParameterBlockConstant(intr.data());
    }
    if (options.fix_X_MT) {
      problem.SetParameterBlockConstant(w_MT);
      problem.SetParameterBlockConstant(t_MT);
    }
    ceres::Solver::Options solver_options;
    solver_options.linear_solver_type = ceres::DENSE_QR;
    solver_options.max_num_iterations = 100;
    solver_options.function_tolerance = 1e-12;
    solver_options.parameter_tolerance = 1e-12;
    solver_options.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    if (!summary.IsSolutionUsable()) {
      throw std::runtime_error("calibration: the solver failed: " + summary.BriefReport());
    }
    X_BC.linear() = RotationExp(Vector3d(w_BC[0], w_BC[1], w_BC[2])) * R0_BC;
    X_BC.translation() = Vector3d(t_BC[0], t_BC[1], t_BC[2]);
    X_MT.linear() = RotationExp(Vector3d(w_MT[0], w_MT[1], w_MT[2])) * R0_MT;
    X_MT.translation() = Vector3d(t_MT[0], t_MT[1], t_MT[2]);
    cam.SetIntrinsics(intr);
    Solved out;
    if (!want_information) return out;
    // Information matrix at the solution; the rotation perturbations are re-centred at zero only
    // up to the last step, which is negligible after convergence (tolerances 1e-12).
    std::vector<double*> blocks = {w_BC, t_BC};
    if (!options.fix_X_MT) {
      blocks.push_back(w_MT);
      blocks.push_back(t_MT);
    }
    if (options.refine_intrinsics) blocks.push_back(intr.data());
    ceres::Problem::EvaluateOptions eval;
    eval.parameter_blocks = blocks;
    ceres::CRSMatrix crs;
    double cost = 0;
    problem.Evaluate(eval, &cost, nullptr, nullptr, &crs);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int r = 0; r < crs.num_rows; ++r) {
      for (int idx = crs.rows[r]; idx < crs.rows[r + 1]; ++idx) J(r, crs.cols[idx]) = crs.values[idx];
    }
    out.H = J.transpose() * J;
    out.num_free = crs.num_cols;
    return out;
  };

  auto frame_rms = [&](int i) {
    double sum = 0;
    for (int k = 0; k < 4; ++k) {
      const auto uv = cam.Project(X_BC.inverse() * observations[i].X_BM * X_MT * corners_T[k]);
      if (!uv) return std::numeric_limits<double>::infinity();
      sum += (*uv - observations[i].corners_px[k]).squaredNorm();
    }
    return std::sqrt(sum / 4);
  };

  solve(false);
  for (int round = 0; round < 4; ++round) {
    std::vector<double> rms;
    for (int i = 0; i < n; ++i) {
      if (used[i]) rms.push_back(frame_rms(i));
    }
    const double threshold =
        std::max(options.outlier_frame_rms_px, options.outlier_factor * Median(rms));
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      if (!used[i]) continue;
      const double e = frame_rms(i);
      if (e > threshold) {
        used[i] = false;
        changed = true;
        std::ostringstream msg;
        msg.precision(3);
        msg << "outlier: corner RMS " << e << " px > " << threshold
            << " px at the solution of the other frames (wrong X_BM, motion during exposure or a "
               "misdetection)";
        reasons[i] = msg.str();
      }
    }
    const int usable = static_cast<int>(std::count(used.begin(), used.end(), true));
    if (usable < options.min_frames) throw too_few(usable);
    if (!changed) break;
    solve(false);
  }

  // Re-estimate the corner noise so that the weights, and the covariance, match the data (posterior
  // variance factor), then solve once more with it.
  for (int round = 0; round < 2; ++round) {
    double sum_sq = 0;
    int count = 0;
    const Pose X_CB = X_BC.inverse();
    for (int i = 0; i < n; ++i) {
      if (!used[i]) continue;
      for (int k = 0; k < 4; ++k) {
        const auto uv = cam.Project(X_CB * observations[i].X_BM * X_MT * corners_T[k]);
        sum_sq += (*uv - observations[i].corners_px[k]).squaredNorm();
        count += 2;
      }
    }
    const int free_params = (options.fix_X_MT ? 6 : 12) +
                            (options.refine_intrinsics ? kNumIntrinsics : 0);
    sigma_px = std::max(0.02, std::sqrt(sum_sq / std::max(1, count - free_params)));
    solve(false);
  }
  const Solved solved = solve(true);

  // ---- Degeneracy: directions of the unknowns the data leave undetermined ----
  const int m = solved.num_free;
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
  const Eigen::MatrixXd H_scaled = scale.asDiagonal() * solved.H * scale.asDiagonal();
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

  // ---- Report ----
  const Eigen::MatrixXd covariance = scale.asDiagonal() * cov_scaled * scale.asDiagonal();
  CalibrationResult result;
  result.X_BC = X_BC;
  result.X_MT = X_MT;
  result.camera = cam;
  result.intrinsics_refined = options.refine_intrinsics;
  for (int i = 0; i < 3; ++i) {
    result.stddev_rotation_rad[i] = std::sqrt(covariance(i, i));
    result.stddev_translation_m[i] = std::sqrt(covariance(3 + i, 3 + i));
  }
  result.corner_sigma_px = sigma_px;
  const Pose X_CB = X_BC.inverse();
  double sum_sq = 0;
  int corners = 0;
  for (const auto& r : rejected) {
    result.frames.push_back(r);
    result.frames.back().used = false;
  }
  double floor_sq = 0;
  for (int i = 0; i < n; ++i) {
    FrameReport rep;
    rep.sample_index = observations[i].sample_index;
    rep.image = observations[i].image;
    rep.used = used[i];
    rep.reason = reasons[i];
    rep.rms_px = frame_rms(i);
    rep.floor_used = used[i] && !floor_points[i].empty();
    const int frame_index = static_cast<int>(result.frames.size());
    for (int k = 0; k < 4; ++k) {
      const auto uv = cam.Project(X_CB * observations[i].X_BM * X_MT * corners_T[k]);
      result.residuals.push_back({frame_index, k, observations[i].corners_px[k], uv.value_or(Vector2d(NAN, NAN))});
      if (used[i] && uv) {
        sum_sq += (*uv - observations[i].corners_px[k]).squaredNorm();
        ++corners;
      }
    }
    if (used[i]) {
      for (const Vector3d& p_C : floor_points[i]) {
        const double z = (X_BC * p_C).z();
        floor_sq += z * z;
        ++result.floor_points;
      }
    }
    result.frames.push_back(rep);
  }
  std::sort(result.frames.begin(), result.frames.end(),
            [](const FrameReport& a, const FrameReport& b) { return a.sample_index < b.sample_index; });
  // Keep residuals pointing at the right frames after sorting.
  std::map<int, int> position;
  for (size_t i = 0; i < result.frames.size(); ++i) position[result.frames[i].sample_index] = static_cast<int>(i);
  for (size_t idx = 0; idx < result.residuals.size(); ++idx) {
    result.residuals[idx].frame = position[observations[idx / 4].sample_index];
  }
  result.rms_reprojection_px = corners > 0 ? std::sqrt(sum_sq / corners) : 0.0;
  result.floor_rms_m = result.floor_points > 0 ? std::sqrt(floor_sq / result.floor_points) : 0.0;
  result.frames_used = static_cast<int>(std::count(used.begin(), used.end(), true));
  result.frames_rejected = static_cast<int>(result.frames.size()) - result.frames_used;
  return result;
}

std::optional<FrameObservation> ObserveFrame(const cv::Mat& image, const cv::Mat& depth,
                                             const Pose& X_BM, int sample_index,
                                             const std::string& name, const CameraModel& camera,
                                             const TagConfig& tag, TagDetector& detector,
                                             FrameReport* rejection) {
  const auto detections = detector.Detect(image);
  const TagDetection* mine = nullptr;
  std::vector<int> others;
  for (const auto& d : detections) {
    if (d.id == tag.id) {
      mine = &d;
    } else {
      others.push_back(d.id);
    }
  }
  if (mine == nullptr) {
    if (rejection != nullptr) {
      rejection->sample_index = sample_index;
      rejection->image = name;
      rejection->used = false;
      if (others.empty()) {
        rejection->reason = "no " + TagFamilyName(tag.family) + " tag detected";
      } else {
        std::ostringstream msg;
        msg << "saw tag id(s)";
        for (int id : others) msg << " " << id;
        msg << " but not id " << tag.id << " (tag.yaml 'ids')";
        rejection->reason = msg.str();
      }
    }
    return std::nullopt;
  }
  FrameObservation obs;
  obs.sample_index = sample_index;
  obs.image = name;
  obs.X_BM = X_BM;
  obs.corners_px = mine->corners_px;
  obs.X_CT = EstimateTagPose(camera, *mine, tag.size_m);
  obs.depth = depth;
  return obs;
}

std::vector<FrameObservation> ExtractObservations(const CalibrationDataset& dataset,
                                                  TagDetector& detector,
                                                  std::vector<FrameReport>* rejected,
                                                  const std::function<void(int, int)>& progress) {
  std::vector<FrameObservation> out;
  const std::string samples = (dataset.folder / "samples.jsonl").string();
  for (size_t i = 0; i < dataset.samples.size(); ++i) {
    const CalibrationSample& s = dataset.samples[i];
    const std::string where = samples + ":" + std::to_string(s.line);
    const cv::Mat image = cv::imread(s.image.string(), cv::IMREAD_COLOR);
    if (image.empty()) {
      throw std::invalid_argument(where + ": field 'image': cannot read an image from " +
                                  s.image.string());
    }
    if (image.cols != dataset.camera.width_px || image.rows != dataset.camera.height_px) {
      throw std::invalid_argument(where + ": image " + s.image.string() + " is " +
                                  std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                                  " but camera.yaml says " + std::to_string(dataset.camera.width_px) +
                                  "x" + std::to_string(dataset.camera.height_px));
    }
    cv::Mat depth;
    if (s.depth) {
      depth = cv::imread(s.depth->string(), cv::IMREAD_ANYDEPTH);
      if (depth.empty() || depth.type() != CV_16UC1) {
        throw std::invalid_argument(where + ": field 'depth': " + s.depth->string() +
                                    " is not a 16-bit depth PNG (uint16 millimetres)");
      }
      if (depth.size() != image.size()) {
        throw std::invalid_argument(where + ": field 'depth': " + s.depth->string() +
                                    " is not aligned to the colour image (size differs)");
      }
    }
    FrameReport report;
    auto obs = ObserveFrame(image, depth, s.X_BM, static_cast<int>(i),
                            s.image.filename().string(), dataset.camera, dataset.tag, detector,
                            &report);
    if (obs) {
      out.push_back(std::move(*obs));
    } else if (rejected != nullptr) {
      rejected->push_back(report);
    }
    if (progress) progress(static_cast<int>(i + 1), static_cast<int>(dataset.samples.size()));
  }
  return out;
}

void SaveCalibrationYaml(const CalibrationResult& r, const std::filesystem::path& path) {
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::BeginMap;
  internal::EmitPose(out, "X_BC", r.X_BC);
  internal::EmitPose(out, "X_MT", r.X_MT);
  out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "image_width" << YAML::Value << r.camera.width_px;
  out << YAML::Key << "image_height" << YAML::Value << r.camera.height_px;
  internal::EmitMatrix(out, "camera_matrix", 3, 3,
                       {r.camera.fx_px, 0, r.camera.cx_px, 0, r.camera.fy_px, r.camera.cy_px, 0, 0, 1});
  out << YAML::Key << "distortion_model" << YAML::Value << "plumb_bob";
  internal::EmitMatrix(out, "distortion_coefficients", 1, 5,
                       {r.camera.distortion.begin(), r.camera.distortion.end()});
  out << YAML::Key << "refined" << YAML::Value << r.intrinsics_refined;
  out << YAML::EndMap;
  out << YAML::Key << "stddev" << YAML::Value << YAML::BeginMap;
  internal::EmitNumbers(out, "translation_m", {r.stddev_translation_m.x(), r.stddev_translation_m.y(),
                                               r.stddev_translation_m.z()});
  internal::EmitNumbers(out, "rotation_rad", {r.stddev_rotation_rad.x(), r.stddev_rotation_rad.y(),
                                              r.stddev_rotation_rad.z()});
  out << YAML::EndMap;
  out << YAML::Key << "rms_reprojection_px" << YAML::Value << r.rms_reprojection_px;
  out << YAML::Key << "frames_used" << YAML::Value << r.frames_used;
  out << YAML::Key << "frames_rejected" << YAML::Value << r.frames_rejected;
  out << YAML::EndMap;
  WriteTextFileAtomically(path, std::string(out.c_str()) + "\n");
}

StoredCalibration LoadCalibrationYaml(const std::filesystem::path& path) {
  const YAML::Node root = internal::LoadYamlFile(path);
  const std::string file = path.string();
  StoredCalibration c;
  c.X_BC = internal::RequirePose(root, "X_BC", file);
  c.X_MT = internal::RequirePose(root, "X_MT", file);
  c.camera.width_px = internal::RequireScalar<int>(root, "camera.image_width", file);
  c.camera.height_px = internal::RequireScalar<int>(root, "camera.image_height", file);
  const auto K = internal::RequireNumbers(root, "camera.camera_matrix", file, 9, true);
  c.camera.fx_px = K[0];
  c.camera.cx_px = K[2];
  c.camera.fy_px = K[4];
  c.camera.cy_px = K[5];
  const auto D = internal::RequireNumbers(root, "camera.distortion_coefficients", file, 5, true);
  for (int i = 0; i < 5; ++i) c.camera.distortion[i] = D[i];
  std::string why;
  if (!c.camera.IsValid(&why)) throw std::invalid_argument(file + ": field 'camera': " + why);
  const auto st = internal::RequireNumbers(root, "stddev.translation_m", file, 3);
  const auto sr = internal::RequireNumbers(root, "stddev.rotation_rad", file, 3);
  c.stddev_translation_m = Vector3d(st[0], st[1], st[2]);
  c.stddev_rotation_rad = Vector3d(sr[0], sr[1], sr[2]);
  c.rms_reprojection_px = internal::RequireScalar<double>(root, "rms_reprojection_px", file);
  return c;
}

CalibrationResult SolveDataset(const CalibrationDataset& dataset, const SolverOptions& options,
                               TagDetectorOptions detector_options,
                               const std::function<void(int, int)>& progress) {
  detector_options.family = dataset.tag.family;
  TagDetector detector(detector_options);
  std::vector<FrameReport> rejected;
  const std::vector<FrameObservation> observations =
      ExtractObservations(dataset, detector, &rejected, progress);
  return SolveCameraToBase(dataset.camera, dataset.tag, observations, rejected, options);
}

}  // namespace whirl::calibration
