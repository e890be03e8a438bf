#pragma once
// Private helpers for reading and writing calibration's YAML files (camera.yaml, tag.yaml,
// calibration.yaml: docs/file-formats.md); every error names the file and the field
// (docs/file-formats.md, "Rules every file follows").

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "whirl/common/pose.h"

namespace whirl::calibration::internal {

YAML::Node LoadYamlFile(const std::filesystem::path& path);

/// The node at a dotted key ("stddev.translation_m"); throws naming the file and key if missing.
YAML::Node RequireNode(const YAML::Node& root, const std::string& key, const std::string& file);

template <typename T>
T RequireScalar(const YAML::Node& root, const std::string& key, const std::string& file) {
  const YAML::Node node = RequireNode(root, key, file);
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw std::invalid_argument(file + ": field '" + key + "' has a value of the wrong type");
  }
}

/// A list of exactly `count` finite numbers at `key` (or at `key.data` when under_data).
std::vector<double> RequireNumbers(const YAML::Node& root, const std::string& key,
                                   const std::string& file, int count, bool under_data = false);

/// A camera_info camera matrix at `key` (camera_matrix: {rows: 3, cols: 3, data: [fx, 0, cx, 0,
/// fy, cy, 0, 0, 1]}; rows and cols optional, 3 when given): {fx, fy, cx, cy}. Throws naming the
/// file and field for another shape or form.
std::array<double, 4> RequireCameraMatrix(const YAML::Node& root, const std::string& key, const std::string& file);

/// A finite number >= 0 at `key`.
double RequireNonNegative(const YAML::Node& root, const std::string& key, const std::string& file);

/// {translation: [3], quaternion_xyzw: [4]} at `key`.
Pose RequirePose(const YAML::Node& root, const std::string& key, const std::string& file);

void EmitMatrix(YAML::Emitter& out, const std::string& key, int rows, int cols,
                const std::vector<double>& data);
void EmitNumbers(YAML::Emitter& out, const std::string& key, const std::vector<double>& data);
void EmitPose(YAML::Emitter& out, const std::string& key, const Pose& X);

}  // namespace whirl::calibration::internal
