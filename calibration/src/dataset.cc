#include "whirl/calibration/dataset.h"
#include "whirl/common/file_io.h"
#include "whirl/common/json_lines.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "yaml_util.h"

namespace whirl::calibration {
namespace {

Eigen::VectorXd JsonNumbers(const nlohmann::json& j, const std::string& key, int count,
                            const std::string& where) {
  if (!j.contains(key)) throw std::invalid_argument(where + ": missing field '" + key + "'");
  const auto& arr = j.at(key);
  if (!arr.is_array() || static_cast<int>(arr.size()) != count) {
    throw std::invalid_argument(where + ": field '" + key + "' must be a list of " +
                                std::to_string(count) + " numbers");
  }
  Eigen::VectorXd v(count);
  for (int i = 0; i < count; ++i) {
    // JSON has no NaN literal; a writer that emits one produces null or a string.
    if (!arr[i].is_number()) {
      throw std::invalid_argument(where + ": field '" + key + "' element " + std::to_string(i) +
                                  " is not a finite number");
    }
    v[i] = arr[i].get<double>();
  }
  return v;
}

}  // namespace

TagConfig LoadTagYaml(const std::filesystem::path& path) {
  const YAML::Node root = internal::LoadYamlFile(path);
  const std::string file = path.string();
  TagConfig tag;
  try {
    tag.family = ParseTagFamily(internal::RequireScalar<std::string>(root, "family", file));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(file + ": field 'family': " + e.what());
  }
  tag.size_m = internal::RequireScalar<double>(root, "size_m", file);
  if (!(tag.size_m > 0.005 && tag.size_m < 2.0)) {
    throw std::invalid_argument(file + ": field 'size_m' = " + std::to_string(tag.size_m) +
                                " is not a tag edge in metres (0.005 .. 2)");
  }
  const YAML::Node ids = internal::RequireNode(root, "ids", file);
  if (!ids.IsSequence() || ids.size() != 1) {
    throw std::invalid_argument(file + ": field 'ids' must list exactly one tag id (whirl "
                                "calibrates with one tag on the mount link)");
  }
  try {
    tag.id = ids[0].as<int>();
  } catch (const YAML::Exception&) {
    throw std::invalid_argument(file + ": field 'ids' holds a value that is not an integer");
  }
  if (tag.id < 0 || tag.id >= TagFamilyCodeCount(tag.family)) {
    throw std::invalid_argument(file + ": field 'ids': tag id " + std::to_string(tag.id) +
                                " does not exist in family " + TagFamilyName(tag.family) +
                                " (ids 0.." + std::to_string(TagFamilyCodeCount(tag.family) - 1) +
                                ")");
  }
  tag.mount_link = internal::RequireScalar<std::string>(root, "mount_link", file);
  if (root["X_MT_prior"]) {
    MountPrior prior;
    prior.X_MT = internal::RequirePose(root, "X_MT_prior", file);
    prior.stddev_m = internal::RequireScalar<double>(root, "X_MT_prior.stddev_m", file);
    prior.stddev_rad = internal::RequireScalar<double>(root, "X_MT_prior.stddev_rad", file);
    if (!(prior.stddev_m > 0) || !(prior.stddev_rad > 0)) {
      throw std::invalid_argument(file + ": fields 'X_MT_prior.stddev_m' and "
                                  "'X_MT_prior.stddev_rad' must be positive");
    }
    tag.X_MT_prior = prior;
  }
  return tag;
}

void SaveTagYaml(const TagConfig& tag, const std::filesystem::path& path) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "family" << YAML::Value << TagFamilyName(tag.family);
  out << YAML::Key << "size_m" << YAML::Value << tag.size_m;
  out << YAML::Key << "ids" << YAML::Value << YAML::Flow << std::vector<int>{tag.id};
  out << YAML::Key << "mount_link" << YAML::Value << tag.mount_link;
  if (tag.X_MT_prior) {
    out << YAML::Key << "X_MT_prior" << YAML::Value << YAML::BeginMap;
    const Eigen::Vector3d t = tag.X_MT_prior->X_MT.translation();
    const Eigen::Vector4d q = QuaternionXyzw(tag.X_MT_prior->X_MT);
    internal::EmitNumbers(out, "translation", {t.x(), t.y(), t.z()});
    internal::EmitNumbers(out, "quaternion_xyzw", {q[0], q[1], q[2], q[3]});
    out << YAML::Key << "stddev_m" << YAML::Value << tag.X_MT_prior->stddev_m;
    out << YAML::Key << "stddev_rad" << YAML::Value << tag.X_MT_prior->stddev_rad;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  WriteTextFileAtomically(path, std::string(out.c_str()) + "\n");
}

CalibrationDataset LoadCalibrationDataset(const std::filesystem::path& folder) {
  if (!std::filesystem::is_directory(folder)) {
    throw std::invalid_argument(folder.string() + ": not a dataset folder");
  }
  CalibrationDataset ds;
  ds.folder = folder;
  ds.camera = LoadCameraYaml(folder / "camera.yaml");
  ds.tag = LoadTagYaml(folder / "tag.yaml");
  const std::filesystem::path samples_path = folder / "samples.jsonl";
  std::ifstream in(samples_path);
  if (!in) throw std::invalid_argument(samples_path.string() + ": file not found");
  ForEachJsonLine(in, samples_path.string(), [&](const nlohmann::json& j, const JsonLine& line) {
    const std::string& where = line.where;
    if (!j.is_object()) throw std::invalid_argument(where + ": not a JSON object");
    CalibrationSample s;
    s.line = line.number;
    if (!j.contains("image") || !j["image"].is_string()) {
      throw std::invalid_argument(where + ": missing field 'image' (a path)");
    }
    s.image = folder / j["image"].get<std::string>();
    if (!std::filesystem::exists(s.image)) {
      throw std::invalid_argument(where + ": field 'image': file not found: " + s.image.string());
    }
    if (j.contains("depth") && !j["depth"].is_null()) {
      if (!j["depth"].is_string()) throw std::invalid_argument(where + ": field 'depth' is not a path");
      s.depth = folder / j["depth"].get<std::string>();
      if (!std::filesystem::exists(*s.depth)) {
        throw std::invalid_argument(where + ": field 'depth': file not found: " +
                                    s.depth->string());
      }
    }
    if (!j.contains("X_BM") || !j["X_BM"].is_object()) {
      throw std::invalid_argument(where + ": missing field 'X_BM'");
    }
    const std::string pose_where = where + ": field 'X_BM'";
    const Eigen::VectorXd t = JsonNumbers(j["X_BM"], "translation", 3, pose_where);
    const Eigen::VectorXd q = JsonNumbers(j["X_BM"], "quaternion_xyzw", 4, pose_where);
    s.X_BM = MakePose(t.head<3>(), q.head<4>(), pose_where);
    ds.samples.push_back(s);
  });
  if (ds.samples.empty()) {
    throw std::invalid_argument(samples_path.string() + ": holds no samples");
  }
  return ds;
}

std::string CalibrationSampleLine(const std::string& image, const std::string& depth, const Pose& X_BM,
                                  const std::map<std::string, double>& joints, std::optional<double> t_s) {
  nlohmann::ordered_json j;
  j["image"] = image;
  if (!depth.empty()) j["depth"] = depth;
  const Eigen::Vector3d t = X_BM.translation();
  const Eigen::Vector4d q = QuaternionXyzw(X_BM);
  j["X_BM"] = {{"translation", {t.x(), t.y(), t.z()}}, {"quaternion_xyzw", {q[0], q[1], q[2], q[3]}}};
  j["joints"] = joints;
  if (t_s) j["t"] = *t_s;
  return j.dump();
}

}  // namespace whirl::calibration
