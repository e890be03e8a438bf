#include "whirl/prior/prior_file.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "whirl/calibration/camera_to_base.h"
#include "whirl/common/file_io.h"
#include "whirl/common/yaml_file.h"

namespace whirl::prior {

using calibration::CameraModel;

std::filesystem::path FramePath(const std::filesystem::path& dir, int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", frame);
  return dir / name;
}

HumanPrior ExtractHumanPriorFromFiles(const std::filesystem::path& detections_jsonl,
                                      const std::filesystem::path& depth_dir,
                                      const std::filesystem::path& camera_yaml,
                                      const std::filesystem::path& calibration_yaml,
                                      const PriorOptions& options) {
  const Detections detections = LoadDetectionsJsonl(detections_jsonl);
  const CameraModel camera = calibration::LoadCameraYaml(camera_yaml);
  const calibration::StoredCalibration calibration =
      calibration::LoadCalibrationYaml(calibration_yaml);
  if (calibration.camera.width_px != camera.width_px ||
      calibration.camera.height_px != camera.height_px) {
    throw std::invalid_argument(calibration_yaml.string() + ": field 'camera': image size " +
                                std::to_string(calibration.camera.width_px) + "x" +
                                std::to_string(calibration.camera.height_px) + " differs from " +
                                camera_yaml.string() + "'s " + std::to_string(camera.width_px) +
                                "x" + std::to_string(camera.height_px) +
                                ": the calibration is of another camera or resolution");
  }
  if (!std::filesystem::is_directory(depth_dir)) {
    throw std::invalid_argument(depth_dir.string() + ": not a folder of depth frames");
  }
  std::map<int, int> line_of_frame;
  for (const DetectionFrame& f : detections.frames) line_of_frame[f.frame] = f.line;
  const auto depth = [&](int frame) {
    const std::filesystem::path path = FramePath(depth_dir, frame);
    const std::string need = " (frame " + std::to_string(frame) + ", needed by " +
                             detections_jsonl.string() + ":" +
                             std::to_string(line_of_frame[frame]) + ")";
    if (!std::filesystem::exists(path)) {
      throw std::invalid_argument(path.string() + ": depth frame not found" + need);
    }
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_ANYDEPTH);
    if (image.empty()) throw std::invalid_argument(path.string() + ": cannot read a PNG" + need);
    if (image.type() != CV_16UC1) {
      throw std::invalid_argument(path.string() + ": not a 16-bit single-channel depth PNG (mm)" +
                                  need);
    }
    return image;
  };
  return ExtractHumanPrior(detections, depth, camera, calibration.X_BC, options);
}

void SavePriorYaml(const HumanPrior& prior, const std::filesystem::path& path) {
  const auto& v = prior.psi.v;
  YAML::Emitter out;
  // 12 significant digits: picometres and picoradians, and short numbers for people.
  out.SetDoublePrecision(12);
  out << YAML::Comment(
      "whirl prior: the human prior of one demonstration (docs/prior.md). psi is "
      "what the learner reads; the named parts repeat it.");
  out << YAML::BeginMap;
  auto numbers = [&out](const char* key, std::initializer_list<double> values) {
    out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double x : values) out << x;
    out << YAML::EndSeq;
  };
  out << YAML::Key << "psi" << YAML::Value << YAML::Flow << std::vector<double>(v.begin(), v.end());
  numbers("w_interaction", {v[0], v[1], v[2]});
  numbers("w_mid", {v[3], v[4], v[5]});
  numbers("w_end", {v[6], v[7], v[8]});
  numbers("yaw_pitch_roll", {v[9], v[10], v[11]});
  out << YAML::Key << "gripper" << YAML::Value << v[12];
  out << YAML::Key << "t_interaction" << YAML::Value << prior.t_interaction_s;
  out << YAML::Key << "t_end" << YAML::Value << prior.t_end_s;
  out << YAML::Key << "frame_interaction" << YAML::Value << prior.frame_interaction;
  out << YAML::Key << "frame_end" << YAML::Value << prior.frame_end;
  out << YAML::Key << "hand" << YAML::Value << HandSideName(prior.hand);
  out << YAML::Key << "orientation_from" << YAML::Value << prior.orientation_from;
  if (prior.reach.limited) {
    // Where the human's hand went, for a person reading the file; the learner reads psi.
    out << YAML::Key << "reach" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "limited_by" << YAML::Value << prior.reach.joint;
    out << YAML::Key << "frame_end" << YAML::Value << prior.reach.frame_end;
    out << YAML::Key << "t_end" << YAML::Value << prior.reach.t_end_s;
    out << YAML::Key << "kept_arc_fraction" << YAML::Value << prior.reach.kept_arc_fraction;
    numbers("human_w_mid", {prior.h_mid_B.x(), prior.h_mid_B.y(), prior.h_mid_B.z()});
    numbers("human_w_end", {prior.h_end_B.x(), prior.h_end_B.y(), prior.h_end_B.z()});
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  if (!out.good()) throw std::runtime_error(path.string() + ": " + out.GetLastError());
  WriteTextFileAtomically(path, std::string(out.c_str()) + "\n");
}

twin::Psi LoadPriorPsi(const std::filesystem::path& path) {
  const std::string file = path.string();
  const YAML::Node root = LoadYamlDocument(path);
  if (!root.IsMap()) throw std::invalid_argument(file + ": not a YAML mapping");
  auto numbers = [&](const char* key, size_t count) {
    const YAML::Node node = root[key];
    if (!node.IsSequence() || node.size() != count) {
      throw std::invalid_argument(file + ": field '" + key + "' must be a list of " +
                                  std::to_string(count) + " numbers");
    }
    std::vector<double> values;
    for (const auto& item : node) {
      try {
        values.push_back(item.as<double>());
      } catch (const YAML::Exception&) {
        throw std::invalid_argument(file + ": field '" + key +
                                    "' holds a value that is not a number");
      }
    }
    return values;
  };
  if (!root["psi"]) throw std::invalid_argument(file + ": missing field 'psi' (13 numbers)");
  const twin::Psi psi =
      twin::Psi::FromVector(numbers("psi", twin::kPsiSize), file + ": field 'psi'");
  const std::pair<const char*, int> parts[] = {
      {"w_interaction", 0}, {"w_mid", 3}, {"w_end", 6}, {"yaw_pitch_roll", 9}};
  auto check = [&](const char* key, double value, int index) {
    if (!(std::abs(value - psi.v[index]) <= 1e-9)) {
      throw std::invalid_argument(file + ": field '" + key + "' disagrees with 'psi' (psi[" +
                                  std::to_string(index) + "] = " + std::to_string(psi.v[index]) +
                                  ", " + key + " gives " + std::to_string(value) +
                                  "); psi is what the learner reads: edit both, or remove " + key);
    }
  };
  for (const auto& [key, offset] : parts) {
    if (!root[key]) continue;
    const std::vector<double> values = numbers(key, 3);
    for (int k = 0; k < 3; ++k) check(key, values[k], offset + k);
  }
  if (root["gripper"]) {
    double g = 0.0;
    try {
      g = root["gripper"].as<double>();
    } catch (const YAML::Exception&) {
      throw std::invalid_argument(file + ": field 'gripper' is not a number");
    }
    check("gripper", g, 12);
  }
  return psi;
}

}  // namespace whirl::prior
