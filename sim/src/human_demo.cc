#include "whirl/sim/human_demo.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "human_demo_internal.h"
#include "whirl/calibration/camera_to_base.h"
#include "whirl/common/file_io.h"
#include "whirl/common/pose.h"
#include "whirl/sim/kitchen_view.h"

// The simulated human demonstration: the options' checks, the public class's methods (the plan
// is made in human_plan.cc) and the files written (WriteSimHumanDemo). The method and the source
// of every number: docs/simulated-kitchen.md.

namespace whirl::sim {

using namespace internal;

// --- Options. ---

bool SimDetectorOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& r) {
    if (why != nullptr) *why = r;
    return false;
  };
  auto probability = [](double p) { return p >= 0.0 && p <= 1.0; };
  if (!(box_noise_fraction >= 0.0 && box_noise_fraction <= 0.5)) {
    return fail("detector.box_noise_fraction must be in [0, 0.5]");
  }
  if (!probability(miss_probability)) return fail("detector.miss_probability must be in [0, 1]");
  if (!probability(min_visible_fraction))
    return fail("detector.min_visible_fraction must be in [0, 1]");
  if (!probability(state_flicker)) return fail("detector.state_flicker must be in [0, 1]");
  if (contact_lag_frames < 0 || contact_lag_frames > 1000) {
    return fail("detector.contact_lag_frames must be in 0..1000");
  }
  if (!probability(side_error)) return fail("detector.side_error must be in [0, 1]");
  if (!(wrist_noise_rad >= 0.0 && wrist_noise_rad <= M_PI)) {
    return fail("detector.wrist_noise_rad must be in [0, pi]");
  }
  return true;
}

bool SimSegmenterOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& r) {
    if (why != nullptr) *why = r;
    return false;
  };
  if (mask_resolution < 2 || mask_resolution > 1024) {
    return fail("segmenter.mask_resolution must be in 2..1024");
  }
  if (!(box_noise_fraction >= 0.0 && box_noise_fraction <= 0.5)) {
    return fail("segmenter.box_noise_fraction must be in [0, 0.5]");
  }
  if (!(miss_probability >= 0.0 && miss_probability <= 1.0)) {
    return fail("segmenter.miss_probability must be in [0, 1]");
  }
  if (min_pixels < 0) return fail("segmenter.min_pixels must be >= 0");
  return true;
}

bool SimHumanOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& r) {
    if (why != nullptr) *why = r;
    return false;
  };
  if (!(fps > 0.0 && fps <= 1000.0)) return fail("fps must be in (0, 1000]");
  if (hand && *hand != "R" && *hand != "L")
    return fail("hand must be \"R\" or \"L\", not \"" + *hand + "\"");
  if (duration_s && !(*duration_s > 0.0 && *duration_s <= 3600.0)) {
    return fail("duration_s must be in (0, 3600]");
  }
  if (!detector.IsValid(why)) return false;
  if (!segmenter.IsValid(why)) return false;
  if (!(calibration_error_m >= 0.0 && calibration_error_m <= 0.5)) {
    return fail("calibration_error_m must be in [0, 0.5]");
  }
  if (!(calibration_error_rad >= 0.0 && calibration_error_rad <= 0.5)) {
    return fail("calibration_error_rad must be in [0, 0.5]");
  }
  if (!(camera.dropout_fraction >= 0.0 && camera.dropout_fraction <= 1.0)) {
    return fail("camera.dropout_fraction must be in [0, 1]");
  }
  if (!(camera.min_depth_m >= 0.0 && camera.max_depth_m > camera.min_depth_m)) {
    return fail("camera.min_depth_m and camera.max_depth_m must satisfy 0 <= min < max");
  }
  if (!(camera.colour_noise_dn >= 0.0) || !(camera.colour_blur_px >= 0.0)) {
    return fail("camera.colour_noise_dn and camera.colour_blur_px must be >= 0");
  }
  if (camera.invalid_band_px_at_640 < 0) return fail("camera.invalid_band_px_at_640 must be >= 0");
  return true;
}

// The constructor, the plan's phases: human_plan.cc.

SimulatedHumanDemo::~SimulatedHumanDemo() = default;
SimulatedHumanDemo::SimulatedHumanDemo(SimulatedHumanDemo&&) noexcept = default;
SimulatedHumanDemo& SimulatedHumanDemo::operator=(SimulatedHumanDemo&&) noexcept = default;

const calibration::CameraModel& SimulatedHumanDemo::camera() const { return plan_->task.camera; }

HumanDemoFrame SimulatedHumanDemo::Frame(int frame, bool render_out_of_view) const {
  const Plan& p = *plan_;
  if (frame < 0 || frame >= p.num_frames) {
    throw std::invalid_argument(p.task.file.string() + ": simulated human: frame " +
                                std::to_string(frame) + " is outside 0.." +
                                std::to_string(p.num_frames - 1));
  }
  HumanDemoFrame out;
  out.frame = frame;
  out.t_s = frame / p.fps;
  const FrameState& f = p.frames[frame];
  if (!render_out_of_view && !f.in_view[0] && !f.in_view[1]) {
    out.detections = p.Detect(frame, nullptr);
    return out;
  }
  out.rgbd = p.Render(frame);
  Observation seen;
  for (int v = 0; v < out.rgbd.label.rows; ++v) {
    auto* row = out.rgbd.label.ptr<std::uint16_t>(v);
    for (int u = 0; u < out.rgbd.label.cols; ++u) {
      switch (row[u]) {
        case kLabelHand:
          seen.hand[0].Add(u, v);
          break;
        case kLabelOtherHand:
          seen.hand[1].Add(u, v);
          break;
        case kLabelObject:
          seen.object.Add(u, v);
          break;
        case kLabelForearmInternal:
          row[u] = kLabelHand;
          break;
        case kLabelOtherForearmInternal:
          row[u] = kLabelOtherHand;
          break;
        default:
          break;
      }
    }
  }
  out.detections = p.Detect(frame, &seen);
  if (p.options.segmenter.enabled) {
    // The person's true pixels: the body and both hands on their forearms.
    const cv::Mat& l = out.rgbd.label;
    out.person_mask =
        p.SegmentPerson(frame, (l == kLabelHand) | (l == kLabelOtherHand) | (l == kLabelPerson));
  }
  return out;
}

// --- Files. ---

namespace {

void WriteFile(const std::filesystem::path& path, const std::string& text) {
  WriteTextFileAtomically(path, text);
}

void WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path.string() + ": cannot write: " + e.what());
  }
  if (!ok) throw std::runtime_error(path.string() + ": cannot write");
}

void EmitVector(YAML::Emitter& out, const char* key, const Vector3d& v) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z()
      << YAML::EndSeq;
}

void EmitPose(YAML::Emitter& out, const char* key, const Pose& X) {
  const Eigen::Vector4d q = QuaternionXyzw(X);
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  EmitVector(out, "translation", X.translation());
  out << YAML::Key << "quaternion_xyzw" << YAML::Value << YAML::Flow << YAML::BeginSeq << q[0]
      << q[1] << q[2] << q[3] << YAML::EndSeq;
  out << YAML::EndMap;
}

std::string TruthYaml(const Task& task, const HumanDemoTruth& t) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::Comment("whirl sim human: the truth of a simulated demonstration of " +
                       task.file.filename().string() +
                       " (docs/simulated-kitchen.md, \"Files\"); B frame, m, rad, s");
  out << YAML::BeginMap;
  out << YAML::Key << "task" << YAML::Value << task.name;
  out << YAML::Key << "hand" << YAML::Value << t.hand;
  out << YAML::Key << "seed" << YAML::Value << t.seed;
  out << YAML::Key << "fps" << YAML::Value << t.fps;
  out << YAML::Key << "num_frames" << YAML::Value << t.num_frames;
  out << YAML::Key << "frame_interaction" << YAML::Value << t.frame_interaction;
  out << YAML::Key << "frame_end" << YAML::Value << t.frame_end;
  out << YAML::Key << "t_interaction" << YAML::Value << t.t_interaction_s;
  out << YAML::Key << "t_mid" << YAML::Value << t.t_mid_s;
  out << YAML::Key << "t_end" << YAML::Value << t.t_end_s;
  EmitVector(out, "h_interaction", t.h_interaction_B);
  EmitVector(out, "h_mid", t.h_mid_B);
  EmitVector(out, "h_end", t.h_end_B);
  EmitVector(out, "grasp_offset", t.grasp_offset_B);
  out << YAML::Key << "object_start" << YAML::Value << t.object_start;
  out << YAML::Key << "object_end" << YAML::Value << t.object_end;
  EmitVector(out, "knuckle_axis", t.knuckle_axis_B);
  Pose X_BH = Pose::Identity();
  X_BH.linear() = t.R_BH_interaction;
  X_BH.translation() = t.h_interaction_B;
  EmitPose(out, "X_BH_interaction", X_BH);
  EmitPose(out, "X_BC_true", t.X_BC_true);
  EmitPose(out, "X_BC_written", t.X_BC_written);
  out << YAML::EndMap;
  if (!out.good()) throw std::runtime_error("ground_truth.yaml: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

std::string TrackCsv(const HumanDemoTruth& t) {
  std::string csv = "frame,t_s,p_BG_x_m,p_BG_y_m,p_BG_z_m,object_q,in_contact,in_view\n";
  char line[160];
  for (int i = 0; i < t.num_frames; ++i) {
    std::snprintf(line, sizeof(line), "%d,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%d\n", i, i / t.fps,
                  t.p_BG[i].x(), t.p_BG[i].y(), t.p_BG[i].z(), t.object_q[i],
                  t.in_contact[i] ? 1 : 0, t.in_view[i] ? 1 : 0);
    csv += line;
  }
  return csv;
}

}  // namespace

HumanDemoTruth WriteSimHumanDemo(const Task& task, const SimHumanOptions& options,
                                 const std::filesystem::path& dir,
                                 const std::function<void(int, int)>& progress) {
  const SimulatedHumanDemo demo(task, options);
  std::vector<std::string> subs = {"frames", "depth", "labels"};
  if (options.segmenter.enabled) subs.push_back("masks");
  for (const std::string& sub : subs) {
    std::error_code ec;
    std::filesystem::create_directories(dir / sub, ec);
    if (ec)
      throw std::runtime_error((dir / sub).string() + ": cannot create the folder (" +
                               ec.message() + ")");
  }
  prior::Detections detections;
  const int n = demo.num_frames();
  for (int i = 0; i < n; ++i) {
    const HumanDemoFrame f = demo.Frame(i, /*render_out_of_view=*/true);
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    WritePng(dir / "frames" / name, f.rgbd.colour_bgr);
    WritePng(dir / "depth" / name, f.rgbd.depth_mm);
    WritePng(dir / "labels" / name, f.rgbd.label);
    if (!f.person_mask.empty()) WritePng(dir / "masks" / name, f.person_mask);
    detections.frames.push_back(f.detections);
    if (progress) progress(i + 1, n);
  }
  const HumanDemoTruth& truth = demo.truth();
  prior::SaveDetectionsJsonl(detections, dir / "detections.jsonl");
  calibration::SaveCameraYaml(task.camera, dir / "camera.yaml");
  calibration::CalibrationResult calibration;
  calibration.X_BC = truth.X_BC_written;
  calibration.X_MT = Pose::Identity();
  calibration.camera = task.camera;
  calibration.stddev_translation_m = Vector3d::Constant(options.calibration_error_m);
  calibration.stddev_rotation_rad = Vector3d::Constant(options.calibration_error_rad);
  calibration::SaveCalibrationYaml(calibration, dir / "calibration.yaml");
  WriteFile(dir / "ground_truth.yaml", TruthYaml(task, truth));
  WriteFile(dir / "ground_truth_track.csv", TrackCsv(truth));
  return truth;
}

}  // namespace whirl::sim
