#include "whirl/live/calibration_capture.h"

#include <algorithm>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "whirl/common/file_io.h"

namespace whirl::live {

namespace {

// How far each joint is moved around the start, as (joint, half range): with the dex wrist its
// three rotations turn the tag; without it the base's rotation and the lift must.
std::vector<std::pair<const char*, double>> Spread(bool dex_wrist) {
  if (dex_wrist) {
    return {{"joint_lift", 0.10},          {"joint_arm", 0.08},         {"joint_wrist_yaw", 0.6},
            {"joint_wrist_pitch", 0.35},   {"joint_wrist_roll", 0.6},   {"rotate_mobile_base", 0.12},
            {"translate_mobile_base", 0.05}};
  }
  return {{"joint_lift", 0.20}, {"joint_arm", 0.10}, {"joint_wrist_yaw", 0.7},
          {"rotate_mobile_base", 0.35}, {"translate_mobile_base", 0.10}};
}

// `v` moved into the joint's limits with a margin (m or rad).
double IntoLimits(const twin::Joint& j, double v) {
  constexpr double kMargin = 0.01;
  if (std::isfinite(j.lower)) v = std::max(v, j.lower + kMargin);
  if (std::isfinite(j.upper)) v = std::min(v, j.upper - kMargin);
  return v;
}

std::string Describe(const calibration::TagConfig& tag) {
  return "tag " + std::to_string(tag.id) + " of family " + calibration::TagFamilyName(tag.family) + " on " +
         tag.mount_link;
}

Pose MountPose(const twin::RobotModel& model, const Eigen::VectorXd& q, const std::string& mount_link) {
  return model.ForwardKinematics(q)[model.LinkIndex(mount_link)];
}

// The solver's verdict on the frames so far: nullopt and its reason while it refuses.
std::optional<calibration::CalibrationResult> TrySolve(const CalibrationCapture& c,
                                                       const std::vector<calibration::FrameObservation>& obs,
                                                       const calibration::SolverOptions& solver, std::string* why) {
  try {
    return calibration::SolveCameraToBase(c.camera, c.tag, obs, {}, solver);
  } catch (const std::exception& e) {  // too few frames, or a direction undetermined
    *why = e.what();
    return std::nullopt;
  }
}

struct Session {
  link::LinkRobot& robot;
  const twin::RobotModel& model;
  const twin::StretchIk& ik;
  const twin::SafetyFilter& filter;
  const CalibrationCaptureOptions& options;
  const std::function<void(const std::string&)>& log;
  calibration::TagDetector detector;
  CalibrationCapture out;
  std::vector<calibration::FrameObservation> obs;

  void Log(const std::string& line) const {
    if (log) log(line);
  }

  // Captures here; keeps the frame when the tag is seen, else returns the reason.
  std::optional<std::string> CaptureHere(int pose) {
    LiveFrame f = CaptureFrame(robot, model);
    calibration::FrameReport rejection;
    const std::string name = "pose " + std::to_string(pose);
    auto o = calibration::ObserveFrame(f.colour_bgr, f.depth_mm, MountPose(model, f.q, out.tag.mount_link),
                                       static_cast<int>(out.frames.size()), name, out.camera, out.tag, detector,
                                       &rejection);
    if (!o) return rejection.reason.empty() ? std::string("the tag is not seen") : rejection.reason;
    obs.push_back(std::move(*o));
    out.frames.push_back(std::move(f));
    return std::nullopt;
  }

  // Moves to the pose and captures there; a pose the screen refuses, or where the tag is not
  // seen, is skipped with its reason.
  void Pose(int k, const Eigen::VectorXd& q) {
    ++out.poses_tried;
    const std::string head = "pose " + std::to_string(k) + ": ";
    try {
      MoveTo(robot, model, ik, filter, q, options.move, std::string("the move to pose ") + std::to_string(k));
    } catch (const MoveScreenedOut& e) {
      out.skipped.push_back(head + e.what());
      Log(head + "skipped: " + e.what());
      return;
    } catch (const MoveRefused& e) {  // the robot refused or stopped: something is in the way
      throw std::runtime_error(e.what());
    }
    if (const auto why = CaptureHere(k)) {
      out.skipped.push_back(head + *why);
      Log(head + "captured, not used: " + *why);
      return;
    }
    Log(head + "captured, tag seen (" + std::to_string(out.frames.size()) + " frames)");
  }
};

}  // namespace

bool CalibrationCaptureOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& s) {
    if (why != nullptr) *why = s;
    return false;
  };
  if (!(tag.size_m > 0)) return fail("tag.size_m must be > 0");
  if (tag.mount_link.empty()) return fail("tag.mount_link is empty");
  if (first_round < 1 || round < 1) return fail("first_round and round must be >= 1");
  if (max_poses < first_round) return fail("max_poses must be >= first_round");
  return true;
}

std::vector<Eigen::VectorXd> PlanCalibrationPoses(const twin::RobotModel& model, const Eigen::VectorXd& q_home,
                                                  int count, std::uint64_t seed) {
  const bool dex = model.HasJoint("joint_wrist_pitch") && model.HasJoint("joint_wrist_roll");
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 0xCA11u);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<Eigen::VectorXd> poses;
  for (int k = 0; k < count; ++k) {
    Eigen::VectorXd q = q_home;
    for (const auto& [name, half] : Spread(dex)) {
      const double u = U(rng);  // drawn for every joint, so that a missing one changes no other draw
      if (!model.HasJoint(name)) continue;
      const twin::Joint& j = model.joints()[model.JointIndex(name)];
      q[j.q_index] = IntoLimits(j, q_home[j.q_index] + half * u);
    }
    poses.push_back(q);
  }
  return poses;
}

namespace {

// The frames at the robot's posture now (the tag must be seen there) and at `count` poses around
// it; the robot goes back to where it started.
void CaptureAround(Session& s, int count, std::uint64_t seed, const std::string& tag_text,
                   const std::function<bool(int)>& enough = {}) {
  const Eigen::VectorXd q_home = PostureNow(s.robot);
  if (const auto missing = s.CaptureHere(0)) {
    throw std::invalid_argument("no " + tag_text + " in view of the camera at the robot's posture now (" + *missing +
                                "): mount the tag, park the robot where the camera sees it, keep the space around "
                                "the arm clear, and capture again; nothing was written");
  }
  s.Log("start posture: tag seen");
  const std::vector<Eigen::VectorXd> poses = PlanCalibrationPoses(s.model, q_home, count, seed);
  for (int k = 0; k < count; ++k) {
    s.Pose(k + 1, poses[k]);
    if (enough && enough(k + 1)) break;
  }
  MoveTo(s.robot, s.model, s.ik, s.filter, q_home, s.options.move, "the move back to the start posture");
}

}  // namespace

calibration::CalibrationCheck CheckCalibrationLive(link::LinkRobot& robot, const twin::RobotModel& model,
                                                   const twin::StretchIk& ik, const twin::SafetyFilter& filter,
                                                   const calibration::StoredCalibration& calibration,
                                                   const std::string& calibration_file, const LiveCheckOptions& options,
                                                   const std::function<void(const std::string&)>& log) {
  RequireSameCamera(robot.capture_camera(), "the robot at " + robot.client().options().connect, calibration.camera,
                    calibration_file, options.camera);
  CalibrationCaptureOptions capture;
  capture.tag = options.tag;
  capture.move = options.move;
  capture.first_round = std::max(1, options.poses);
  capture.max_poses = std::max(capture.first_round, options.max_poses);
  calibration::TagDetectorOptions detector = options.detector;
  detector.family = options.tag.family;
  Session s{robot, model, ik, filter, capture, log, calibration::TagDetector(detector), {}, {}};
  s.out.camera = calibration.camera;
  s.out.tag = options.tag;
  std::optional<calibration::CalibrationCheck> check;
  const auto judge = [&] {
    try {
      check = calibration::CheckCalibration(calibration, options.tag, s.obs, {}, options.limits);
    } catch (const std::invalid_argument& e) {  // fewer than 3 usable frames so far
      s.Log(std::string("the check cannot judge yet: ") + e.what());
      check.reset();
    }
  };
  CaptureAround(s, capture.max_poses, options.seed, Describe(options.tag), [&](int done) {
    if (done < capture.first_round || (done - capture.first_round) % std::max(1, options.round) != 0) return false;
    judge();
    if (check && check->verdict == calibration::CheckVerdict::kInconclusive) s.Log("inconclusive so far: more poses");
    return check && check->verdict != calibration::CheckVerdict::kInconclusive;
  });
  // Never judged yet (max_poses not on a round): judged now, and its refusal thrown.
  return check ? *check : calibration::CheckCalibration(calibration, options.tag, s.obs, {}, options.limits);
}

CalibrationCapture CaptureCalibration(link::LinkRobot& robot, const twin::RobotModel& model,
                                      const twin::StretchIk& ik, const twin::SafetyFilter& filter,
                                      const CalibrationCaptureOptions& options,
                                      const std::function<void(const std::string&)>& log) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("calibration capture: " + why);
  calibration::TagDetectorOptions detector = options.detector;
  detector.family = options.tag.family;
  Session s{robot, model, ik, filter, options, log, calibration::TagDetector(detector), {}, {}};
  s.out.camera = robot.capture_camera();
  s.out.tag = options.tag;
  std::optional<calibration::CalibrationResult> solved;
  std::string refusal = "no pose captured";
  CaptureAround(s, options.max_poses, options.seed, Describe(options.tag), [&](int done) {
    if (done < options.first_round || (done - options.first_round) % options.round != 0) return false;
    solved = TrySolve(s.out, s.obs, options.solver, &refusal);
    s.Log(solved ? "the solver accepts the " + std::to_string(s.out.frames.size()) + " frames"
                 : "the solver refuses the frames so far: " + refusal);
    return solved.has_value();
  });
  if (!solved) solved = TrySolve(s.out, s.obs, options.solver, &refusal);
  if (!solved) {
    throw std::runtime_error("after " + std::to_string(s.out.poses_tried) + " poses (" +
                             std::to_string(s.out.frames.size()) + " with the tag seen) the solver still refuses: " +
                             refusal + "; nothing was written");
  }
  s.out.solution = *solved;
  return std::move(s.out);
}

void WriteCalibrationDataset(const CalibrationCapture& capture, const twin::RobotModel& model,
                             const std::filesystem::path& folder) {
  WriteFolderWhole(folder, [&](const std::filesystem::path& dir) {
    std::string samples;
    for (std::size_t i = 0; i < capture.frames.size(); ++i) {
      const LiveFrame& f = capture.frames[i];
      char name[32];
      std::snprintf(name, sizeof(name), "%03zu.png", i);
      WriteBinaryFileAtomically(dir / "frames" / name, f.colour_png);
      if (!f.depth_png.empty()) WriteBinaryFileAtomically(dir / "depth" / name, f.depth_png);
      samples += calibration::CalibrationSampleLine(std::string("frames/") + name,
                                                    f.depth_png.empty() ? "" : std::string("depth/") + name,
                                                    MountPose(model, f.q, capture.tag.mount_link),
                                                    JointMap(model, f.q), f.t_s) +
                 "\n";
    }
    WriteTextFileAtomically(dir / "samples.jsonl", samples);
    calibration::SaveCameraYaml(capture.camera, dir / "camera.yaml");
    calibration::SaveTagYaml(capture.tag, dir / "tag.yaml");
  });
}

}  // namespace whirl::live
