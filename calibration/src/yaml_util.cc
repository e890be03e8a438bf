#include "yaml_util.h"

#include "whirl/common/yaml_file.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>


namespace whirl::calibration::internal {

YAML::Node LoadYamlFile(const std::filesystem::path& path) {
  YAML::Node root = LoadYamlDocument(path);
  if (!root.IsMap()) throw std::invalid_argument(path.string() + ": not a YAML mapping");
  return root;
}

YAML::Node RequireNode(const YAML::Node& root, const std::string& key, const std::string& file) {
  YAML::Node node = YAML::Clone(root);
  std::stringstream parts(key);
  std::string part;
  while (std::getline(parts, part, '.')) {
    if (!node.IsMap() || !node[part]) {
      throw std::invalid_argument(file + ": missing field '" + key + "'");
    }
    node = node[part];
  }
  return node;
}

std::vector<double> RequireNumbers(const YAML::Node& root, const std::string& key,
                                   const std::string& file, int count, bool under_data) {
  const std::string full = under_data ? key + ".data" : key;
  const YAML::Node node = RequireNode(root, full, file);
  if (!node.IsSequence() || static_cast<int>(node.size()) != count) {
    throw std::invalid_argument(file + ": field '" + full + "' must be a list of " +
                                std::to_string(count) + " numbers");
  }
  std::vector<double> values;
  for (const auto& item : node) {
    double v = 0;
    try {
      v = item.as<double>();
    } catch (const YAML::Exception&) {
      throw std::invalid_argument(file + ": field '" + full + "' holds a value that is not a number");
    }
    if (!std::isfinite(v)) {
      throw std::invalid_argument(file + ": field '" + full + "' holds a non-finite number");
    }
    values.push_back(v);
  }
  return values;
}

std::array<double, 4> RequireCameraMatrix(const YAML::Node& root, const std::string& key, const std::string& file) {
  for (const char* dim : {"rows", "cols"}) {
    const YAML::Node n = RequireNode(root, key, file)[dim];
    if (n && (!n.IsScalar() || n.Scalar() != "3")) {
      throw std::invalid_argument(file + ": field '" + key + "." + dim + "' must be 3 (a 3x3 camera matrix)");
    }
  }
  const auto K = RequireNumbers(root, key, file, 9, /*under_data=*/true);
  if (K[1] != 0.0 || K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) {
    throw std::invalid_argument(file + ": field '" + key + ".data' is not of the form [fx, 0, cx, 0, fy, cy, 0, 0, 1]");
  }
  return {K[0], K[4], K[2], K[5]};
}

double RequireNonNegative(const YAML::Node& root, const std::string& key, const std::string& file) {
  const double v = RequireScalar<double>(root, key, file);
  if (!std::isfinite(v) || v < 0) {
    throw std::invalid_argument(file + ": field '" + key + "' must be a finite number >= 0, not " +
                                RequireNode(root, key, file).Scalar());
  }
  return v;
}

Pose RequirePose(const YAML::Node& root, const std::string& key, const std::string& file) {
  const auto t = RequireNumbers(root, key + ".translation", file, 3);
  const auto q = RequireNumbers(root, key + ".quaternion_xyzw", file, 4);
  return MakePose(Eigen::Vector3d(t[0], t[1], t[2]), Eigen::Vector4d(q[0], q[1], q[2], q[3]),
                  file + ": field '" + key + "'");
}

void EmitNumbers(YAML::Emitter& out, const std::string& key, const std::vector<double>& data) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double v : data) out << v;
  out << YAML::EndSeq;
}

void EmitMatrix(YAML::Emitter& out, const std::string& key, int rows, int cols,
                const std::vector<double>& data) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rows" << YAML::Value << rows;
  out << YAML::Key << "cols" << YAML::Value << cols;
  EmitNumbers(out, "data", data);
  out << YAML::EndMap;
}

void EmitPose(YAML::Emitter& out, const std::string& key, const Pose& X) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  const Eigen::Vector3d t = X.translation();
  const Eigen::Vector4d q = QuaternionXyzw(X);
  EmitNumbers(out, "translation", {t.x(), t.y(), t.z()});
  EmitNumbers(out, "quaternion_xyzw", {q[0], q[1], q[2], q[3]});
  out << YAML::EndMap;
}

}  // namespace whirl::calibration::internal
