/// @file Camera-to-base accuracy: SolveCameraToBase against OpenCV's hand-eye solvers on synthetic
/// datasets with ground truth. The set-up is eye-to-hand (camera C fixed beside the robot, tag T on
/// the gripper link M), so OpenCV's eye-in-hand formulation is fed the inverted robot poses:
///
///   calibrateHandEye:           "gripper2base" = X_MB, "target2cam" = X_CT
///                               -> "cam2gripper" = X_BC
///                               (X_MB X_BC X_CT = X_MT is the constant "target2base").
///   calibrateRobotWorldHandEye: "world2cam" = X_CT, "base2gripper" = X_BM
///                               -> "base2world" = X_TM, "gripper2cam" = X_CB
///                               (X_CT X_TM = X_CB X_BM is its A X = Z B).
///
/// Prints a Markdown table of the median X_BC errors over seeds to stdout, progress to stderr.
/// Usage: bench_hand_eye [--seeds N]

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "whirl/calibration/camera_to_base.h"
#include "whirl/calibration/tag_detector.h"
#include "whirl/common/pose.h"
#include "../tests/calibration/views.h"

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

using whirl::calibration::CalibrationResult;
using whirl::calibration::FrameObservation;
using whirl::calibration::FrameReport;
using whirl::Pose;
using whirl::sim::CalibrationMotion;
using whirl::sim::CalibrationViews;

/// A kind of calibration data: how the robot moves and whether depth frames (the floor) are given.
struct DataKind {
  std::string name;
  CalibrationMotion motion;
  bool depth;
};

/// One dataset's detected frames, with the ground truth.
struct Observed {
  CalibrationViews dataset;
  std::vector<FrameObservation> observations;
  std::vector<FrameReport> rejected;
  /// Per observation, the rotation error (deg) of the single-frame tag pose X_CT that the OpenCV
  /// methods are fed, against the true X_CT.
  std::vector<double> tag_rotation_errors_deg;
};

/// A method's X_BC, with its 1σ per axis of B when the method reports one (NaN otherwise).
struct Estimate {
  Pose X_BC;
  Eigen::Vector3d stddev_translation_m = Eigen::Vector3d::Constant(kNaN);
  Eigen::Vector3d stddev_rotation_rad = Eigen::Vector3d::Constant(kNaN);
};

/// A calibration method: X_BC from the observations; throws on failure.
struct Method {
  std::string name;
  std::function<Estimate(const Observed&)> solve;
};

/// One method's outcome on one dataset.
struct Trial {
  bool ok = false;
  double translation_error_mm = 0.0;
  double rotation_error_deg = 0.0;
  /// The largest |error| / 1σ over the six axes (translation and rotation in B); NaN without σ.
  double max_error_sigmas = kNaN;
  std::string failure;
};

cv::Mat RotationMat(const Pose& X) {
  cv::Mat R;
  cv::eigen2cv(Eigen::Matrix3d(X.linear()), R);
  return R;
}

cv::Mat TranslationMat(const Pose& X) {
  cv::Mat t;
  cv::eigen2cv(Eigen::Vector3d(X.translation()), t);
  return t;
}

Pose PoseFromMats(const cv::Mat& R, const cv::Mat& t) {
  Eigen::Matrix3d R_AB;
  Eigen::Vector3d p_AB;
  cv::cv2eigen(R, R_AB);
  cv::cv2eigen(t, p_AB);
  Pose X_AB = Pose::Identity();
  X_AB.linear() = R_AB;
  X_AB.translation() = p_AB;
  return X_AB;
}

Estimate SolveOurs(const Observed& o) {
  const CalibrationResult result =
      whirl::calibration::SolveCameraToBase(o.dataset.camera, o.dataset.tag, o.observations,
                                            o.rejected, whirl::calibration::SolverOptions{});
  return {result.X_BC, result.stddev_translation_m, result.stddev_rotation_rad};
}

Estimate SolveOpenCvHandEye(const Observed& o, cv::HandEyeCalibrationMethod method) {
  std::vector<cv::Mat> R_MB, p_MB, R_CT, p_CT;
  for (const FrameObservation& obs : o.observations) {
    const Pose X_MB = obs.X_BM.inverse();
    R_MB.push_back(RotationMat(X_MB));
    p_MB.push_back(TranslationMat(X_MB));
    R_CT.push_back(RotationMat(obs.X_CT.X_CT));
    p_CT.push_back(TranslationMat(obs.X_CT.X_CT));
  }
  cv::Mat R_BC, p_BC;
  cv::calibrateHandEye(R_MB, p_MB, R_CT, p_CT, R_BC, p_BC, method);
  return {PoseFromMats(R_BC, p_BC)};
}

Estimate SolveOpenCvRobotWorldHandEye(const Observed& o,
                                      cv::RobotWorldHandEyeCalibrationMethod method) {
  std::vector<cv::Mat> R_CT, p_CT, R_BM, p_BM;
  for (const FrameObservation& obs : o.observations) {
    R_CT.push_back(RotationMat(obs.X_CT.X_CT));
    p_CT.push_back(TranslationMat(obs.X_CT.X_CT));
    R_BM.push_back(RotationMat(obs.X_BM));
    p_BM.push_back(TranslationMat(obs.X_BM));
  }
  cv::Mat R_TM, p_TM, R_CB, p_CB;
  cv::calibrateRobotWorldHandEye(R_CT, p_CT, R_BM, p_BM, R_TM, p_TM, R_CB, p_CB, method);
  return {PoseFromMats(R_CB, p_CB).inverse()};
}

std::vector<Method> Methods() {
  std::vector<Method> methods = {{"SolveCameraToBase (whirl)", SolveOurs}};
  const std::vector<std::pair<std::string, cv::HandEyeCalibrationMethod>> hand_eye = {
      {"TSAI", cv::CALIB_HAND_EYE_TSAI},
      {"PARK", cv::CALIB_HAND_EYE_PARK},
      {"HORAUD", cv::CALIB_HAND_EYE_HORAUD},
      {"ANDREFF", cv::CALIB_HAND_EYE_ANDREFF},
      {"DANIILIDIS", cv::CALIB_HAND_EYE_DANIILIDIS}};
  for (const auto& [name, method] : hand_eye) {
    methods.push_back({"cv::calibrateHandEye " + name,
                       [method](const Observed& o) { return SolveOpenCvHandEye(o, method); }});
  }
  const std::vector<std::pair<std::string, cv::RobotWorldHandEyeCalibrationMethod>> robot_world = {
      {"SHAH", cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH}, {"LI", cv::CALIB_ROBOT_WORLD_HAND_EYE_LI}};
  for (const auto& [name, method] : robot_world) {
    methods.push_back({"cv::calibrateRobotWorldHandEye " + name, [method](const Observed& o) {
                         return SolveOpenCvRobotWorldHandEye(o, method);
                       }});
  }
  return methods;
}

/// Generates a dataset and detects the tag in every frame, as `whirl calibrate` would.
Observed Observe(const DataKind& kind, std::uint64_t seed) {
  whirl::sim::CalibrationViewOptions options = whirl::testing::DrawnSetUp(seed, seed);
  options.motion = kind.motion;
  options.depth = kind.depth;
  Observed o;
  o.dataset = whirl::testing::RenderViews(options);
  whirl::calibration::TagDetectorOptions detector_options;
  detector_options.family = o.dataset.tag.family;
  whirl::calibration::TagDetector detector(detector_options);
  for (size_t i = 0; i < o.dataset.frames.size(); ++i) {
    const auto& frame = o.dataset.frames[i];
    FrameReport rejection;
    auto obs = whirl::calibration::ObserveFrame(
        frame.colour_bgr, frame.depth_mm, frame.X_BM, static_cast<int>(i),
        "frame " + std::to_string(i), o.dataset.camera, o.dataset.tag, detector, &rejection);
    if (obs) {
      const Pose X_CT_true = o.dataset.X_BC.inverse() * frame.X_BM_true * o.dataset.X_MT;
      o.tag_rotation_errors_deg.push_back(
          whirl::RotationAngleBetween(obs->X_CT.X_CT.linear(), X_CT_true.linear()) *
          kDegPerRad);
      o.observations.push_back(std::move(*obs));
    } else {
      o.rejected.push_back(rejection);
    }
  }
  return o;
}

Trial Run(const Method& method, const Observed& o) {
  Trial trial;
  try {
    const Estimate estimate = method.solve(o);
    const Pose& X_BC = estimate.X_BC;
    if (!X_BC.matrix().allFinite()) {
      trial.failure = "non-finite result";
      return trial;
    }
    const Pose& X_BC_true = o.dataset.X_BC;
    const Eigen::Vector3d error_translation_m = X_BC.translation() - X_BC_true.translation();
    // The solver's rotation convention: R_BC_true = Exp(w) R_BC, w about B's axes.
    const Eigen::Vector3d error_rotation_rad =
        whirl::RotationLog(X_BC_true.linear() * X_BC.linear().transpose());
    trial.translation_error_mm = 1000.0 * error_translation_m.norm();
    trial.rotation_error_deg =
        whirl::RotationAngleBetween(X_BC.linear(), X_BC_true.linear()) * kDegPerRad;
    trial.max_error_sigmas = std::max(
        error_translation_m.cwiseAbs().cwiseQuotient(estimate.stddev_translation_m).maxCoeff(),
        error_rotation_rad.cwiseAbs().cwiseQuotient(estimate.stddev_rotation_rad).maxCoeff());
    trial.ok = true;
  } catch (const cv::Exception& e) {
    trial.failure = "OpenCV: " + e.err;
  } catch (const std::exception& e) {
    trial.failure = e.what();
  }
  return trial;
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

/// First line of an exception message, shortened for a table cell (no '|').
std::string ShortReason(const std::string& what) {
  std::string s = what.substr(0, what.find('\n'));
  std::replace(s.begin(), s.end(), '|', '/');
  constexpr size_t kMaxChars = 90;
  if (s.size() > kMaxChars) s = s.substr(0, kMaxChars - 3) + "...";
  return s;
}

/// Two table cells (mm, deg): medians over the seeds that succeeded, with the failures counted.
std::string Cells(const std::vector<Trial>& trials) {
  std::vector<double> mm, deg;
  std::map<std::string, int> failures;
  for (const Trial& t : trials) {
    if (t.ok) {
      mm.push_back(t.translation_error_mm);
      deg.push_back(t.rotation_error_deg);
    } else {
      ++failures[ShortReason(t.failure)];
    }
  }
  std::ostringstream note;
  for (const auto& [reason, count] : failures) {
    note << " (failed " << count << "/" << trials.size() << ": " << reason << ")";
  }
  if (mm.empty()) return "failed: " + ShortReason(trials.front().failure) + " | -";
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << Median(mm) << note.str() << " | "
      << std::setprecision(3) << Median(deg);
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Camera-to-base accuracy: whirl's solver against OpenCV's hand-eye methods"};
  int seeds = 20;
  app.add_option("--seeds", seeds, "number of seeds (datasets per kind), 0 .. N-1")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  const std::vector<DataKind> kinds = {{"dex", CalibrationMotion::kDexWrist, false},
                                       {"yaw+floor", CalibrationMotion::kYawOnly, true}};
  const std::vector<Method> methods = Methods();
  // trials[kind][method][seed]
  std::vector<std::vector<std::vector<Trial>>> trials(
      kinds.size(), std::vector<std::vector<Trial>>(methods.size()));
  std::vector<std::vector<double>> tag_rotation_errors_deg(kinds.size());
  for (size_t k = 0; k < kinds.size(); ++k) {
    for (int seed = 0; seed < seeds; ++seed) {
      const Observed o = Observe(kinds[k], static_cast<std::uint64_t>(seed));
      tag_rotation_errors_deg[k].insert(tag_rotation_errors_deg[k].end(),
                                        o.tag_rotation_errors_deg.begin(),
                                        o.tag_rotation_errors_deg.end());
      std::cerr << kinds[k].name << " seed " << seed << ": " << o.observations.size()
                << " frames with the tag, " << o.rejected.size() << " rejected;";
      for (size_t m = 0; m < methods.size(); ++m) {
        trials[k][m].push_back(Run(methods[m], o));
        const Trial& t = trials[k][m].back();
        if (m == 0 && t.ok) {
          std::cerr << " whirl " << std::fixed << std::setprecision(2) << t.translation_error_mm
                    << " mm " << std::setprecision(3) << t.rotation_error_deg << " deg ("
                    << std::setprecision(1) << t.max_error_sigmas << " sigma)";
        } else if (m == 0) {
          std::cerr << " whirl failed: " << ShortReason(t.failure);
        }
      }
      std::cerr << "\n";
    }
  }

  std::cout << "X_BC error against ground truth, median over " << seeds
            << " seeds (20 poses of the simulated kitchen A calibration views, each seed its own set-up)\n\n"
            << "| method | dex mm | dex deg | yaw+floor mm | yaw+floor deg |\n"
            << "|---|---|---|---|---|\n";
  for (size_t m = 0; m < methods.size(); ++m) {
    std::cout << "| " << methods[m].name;
    for (size_t k = 0; k < kinds.size(); ++k) std::cout << " | " << Cells(trials[k][m]);
    std::cout << " |\n";
  }
  // Whether the solver's reported 1σ is honest: the worst axis error in units of its own σ.
  std::cout << "\nSolveCameraToBase's reported uncertainty: seeds with every axis of X_BC "
               "within 3 sigma";
  for (size_t k = 0; k < kinds.size(); ++k) {
    int solved = 0, within = 0;
    std::vector<double> ratios;
    for (const Trial& t : trials[k][0]) {
      if (!t.ok) continue;
      ++solved;
      if (t.max_error_sigmas <= 3.0) ++within;
      ratios.push_back(t.max_error_sigmas);
    }
    std::cout << (k == 0 ? ": " : "; ") << kinds[k].name << " " << within << "/" << solved;
    if (!ratios.empty()) {
      std::cout << " (median worst axis " << std::fixed << std::setprecision(2) << Median(ratios)
                << " sigma)";
    }
  }
  std::cout << "\n";
  // What the OpenCV methods start from: single-frame tag poses of a 0.10 m tag 1-2 m away.
  // Errors of tens of degrees are the other planar (IPPE) solution chosen.
  std::cout << "Single-frame X_CT rotation error fed to OpenCV";
  for (size_t k = 0; k < kinds.size(); ++k) {
    const std::vector<double>& e = tag_rotation_errors_deg[k];
    const auto flipped = std::count_if(e.begin(), e.end(), [](double deg) { return deg > 30.0; });
    std::cout << (k == 0 ? ": " : "; ") << kinds[k].name << " median " << std::setprecision(2)
              << Median(e) << " deg, " << flipped << "/" << e.size() << " frames > 30 deg";
  }
  std::cout << "\n";
  return 0;
}
