#include "whirl/common/yaml_file.h"
#include "whirl/twin/config.h"

#include <cmath>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace whirl::twin {
namespace {

// The dry-run config (docs/file-formats.md, "The dry-run config"): the shared field reader, plus
// its vectors and speed maps.
struct Reader : YamlFields {
  using YamlFields::YamlFields;
  Eigen::Vector3d Vector(const YAML::Node& v, const std::string& key) const {
    const std::vector<double> x = Numbers(v, key, 3);
    return {x[0], x[1], x[2]};
  }
  std::map<std::string, double> Speeds(const YAML::Node& v, const std::string& key) const {
    if (!v.IsMap()) Fail(key, "must map joint names to speeds");
    std::map<std::string, double> out;
    for (const auto& kv : v) {
      const std::string name = Key(kv.first, key);
      out[name] = Number(kv.second, key + "." + name);
    }
    return out;
  }
};

}  // namespace

DryRunConfig LoadDryRunConfigYaml(const std::filesystem::path& path) {
  const std::string file = path.string();
  const YAML::Node root = LoadYamlDocument(path);
  const Reader r(file);
  DryRunConfig c;
  if (root.IsNull()) return c;
  r.RequireMap(root, "(top level)");
  for (const auto& section : root) {
    const std::string name = r.Key(section.first, "");
    const YAML::Node& s = section.second;
    r.RequireMap(s, name);
    for (const auto& kv : s) {
      const std::string k = r.Key(kv.first, name);
      const std::string key = name + "." + k;
      const YAML::Node& v = kv.second;
      c.given.insert(key);
      if (name == "scene") {
        if (k == "resolution_m") c.scene.resolution_m = r.Number(v, key);
        else if (k == "floor_height_m") c.scene.floor_height_m = r.Number(v, key);
        else if (k == "self_filter_padding_m") c.scene.self_filter_padding_m = r.Number(v, key);
        else if (k == "min_points_per_voxel") c.scene.min_points_per_voxel = r.Integer(v, key);
        else r.Unknown(key);
      } else if (name == "trajectory") {
        if (k == "approach_m") c.trajectory.approach_m = r.Number(v, key);
        else if (k == "retract_m") c.trajectory.retract_m = r.Number(v, key);
        else if (k == "max_step_m") c.trajectory.max_step_m = r.Number(v, key);
        else if (k == "max_step_rad") c.trajectory.max_step_rad = r.Number(v, key);
        else if (k == "gripper_s") c.trajectory.gripper_s = r.Number(v, key);
        else if (k == "fallback_speed") c.trajectory.fallback_speed = r.Number(v, key);
        else if (k == "base_speed_unstowed") c.trajectory.base_speed_unstowed = r.Number(v, key);
        else if (k == "speeds") {
          for (const auto& [joint, speed] : r.Speeds(v, key)) c.trajectory.speeds[joint] = speed;
        } else r.Unknown(key);
      } else if (name == "screen") {
        if (k == "workspace_min") c.screen.workspace_B.min() = r.Vector(v, key);
        else if (k == "workspace_max") c.screen.workspace_B.max() = r.Vector(v, key);
        else if (k == "clearance_m") c.screen.clearance_m = r.Number(v, key);
        else if (k == "self_clearance_m") c.screen.self_clearance_m = r.Number(v, key);
        else if (k == "contact_radius_m") c.screen.contact_radius_m = r.Number(v, key);
        else if (k == "gripper_root_joint") c.screen.gripper_root_joint = r.String(v, key);
        else if (k == "base_speed_unstowed") c.screen.base_speed_unstowed = r.Number(v, key);
        else if (k == "max_speeds") {
          for (const auto& [joint, speed] : r.Speeds(v, key)) c.screen.max_speeds[joint] = speed;
        } else r.Unknown(key);
      } else {
        r.Unknown(name);
      }
    }
  }
  std::string why;
  if (!c.scene.IsValid(&why)) throw std::invalid_argument(file + ": scene: " + why);
  if (!c.trajectory.IsValid(&why)) throw std::invalid_argument(file + ": trajectory: " + why);
  if (!c.screen.IsValid(&why)) throw std::invalid_argument(file + ": screen: " + why);
  return c;
}

}  // namespace whirl::twin
