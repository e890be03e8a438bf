#include "whirl/twin/dry_run.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "whirl/common/json_lines.h"

namespace whirl::twin {

Scene SceneForDryRun(const calibration::PointCloud& cloud, const std::string& scene_path,
                     const DryRunConfig& config, const std::string& config_path) {
  // The scene file is already filtered (`whirl scene`): keep every point, floor band included.
  SceneOptions options = config.scene;
  options.floor_height_m = std::numeric_limits<double>::lowest();
  // A scene file keeps the voxel edge it was made with: its voxel centres stand for cubes of
  // that edge, and smaller cubes would shrink what the camera saw.
  if (const auto made_at = SceneResolutionFromComments(cloud.comments, scene_path)) {
    if (config.given.count("scene.resolution_m") && config.scene.resolution_m != *made_at) {
      throw std::invalid_argument(scene_path + " was made with " + std::to_string(*made_at) +
                                  " m voxels but " + config_path + " asks for scene.resolution_m " +
                                  std::to_string(config.scene.resolution_m));
    }
    options.resolution_m = *made_at;
  }
  return Scene::FromPoints(cloud.points, options);
}

std::vector<Psi> ReadSamplesJsonl(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path.string() + ": file not found");
  std::vector<Psi> out;
  ForEachJsonLine(in, path.string(), [&](const nlohmann::json& j, const JsonLine& line) {
    if (!j.is_object() || !j.contains("psi")) {
      throw std::invalid_argument(line.where + ": missing field 'psi' (a list of " +
                                  std::to_string(kPsiSize) + " numbers)");
    }
    out.push_back(Psi::FromJson(j["psi"], line.where + ": field 'psi'"));
  });
  if (out.empty()) throw std::invalid_argument(path.string() + ": holds no samples");
  return out;
}

std::vector<Psi> ResidualsAround(const Psi& center, std::vector<double> sigma, int count,
                                 std::uint64_t seed) {
  if (sigma.size() == 1) sigma.assign(kPsiSize, sigma[0]);
  if (sigma.size() != static_cast<std::size_t>(kPsiSize)) {
    throw std::invalid_argument("--sigma: give 1 or " + std::to_string(kPsiSize) + " numbers");
  }
  if (count < 1) throw std::invalid_argument("--count must be >= 1");
  const PsiArray scale = DefaultPsiScale();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Psi> out;
  for (int i = 0; i < count; ++i) {
    Psi d;
    for (int k = 0; k < kPsiSize; ++k) d.v[k] = n(rng) * sigma[k] * scale[k];
    out.push_back(center + d);
  }
  return out;
}

std::string VerdictJsonLine(std::size_t index, const Verdict& v) {
  nlohmann::ordered_json j;
  j["index"] = index;
  j["ok"] = v.ok;
  j["reason"] = v.reason;
  j["step"] = v.step;
  j["link"] = v.link;
  if (v.obstacle_B) {  // to 0.1 mm: the scene's points are float32
    auto mm10 = [](double x) { return std::round(x * 1e4) / 1e4; };
    j["obstacle"] = {mm10(v.obstacle_B->x()), mm10(v.obstacle_B->y()), mm10(v.obstacle_B->z())};
  }
  if (!v.detail.empty()) j["detail"] = v.detail;
  return j.dump();
}

}  // namespace whirl::twin
