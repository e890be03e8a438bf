#include <cmath>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

#include "whirl/common/yaml_file.h"
#include "whirl/learner/whirl.h"

namespace whirl::learner {

WhirlConfig LoadWhirlConfigYaml(const std::filesystem::path& path) {
  const YAML::Node root = LoadYamlDocument(path);
  const YamlFields r(path.string());
  WhirlConfig c;
  if (root.IsNull()) return c;
  if (!root.IsMap()) throw std::invalid_argument(r.file() + ": not a YAML mapping");
  for (const auto& kv : root) {
    const std::string key = r.Key(kv.first, "");
    const YAML::Node& v = kv.second;
    if (key == "iterations") c.iterations = r.Integer(v, key);
    else if (key == "samples") c.samples = r.Integer(v, key);
    else if (key == "elites") c.elites = r.Integer(v, key);
    else if (key == "explore_probability") c.explore_probability = r.Number(v, key);
    else if (key == "sigma") c.sigma = r.Number(v, key);
    else if (key == "max_attempts") c.max_attempts = r.Integer(v, key);
    else if (key == "agent_agnostic") c.agent_agnostic = r.Bool(v, key);
    else if (key == "agent_agnostic_change") c.agent_agnostic_change = r.Bool(v, key);
    else if (key == "behaviour_cloning") c.behaviour_cloning = r.Bool(v, key);
    else if (key == "test_samples") c.test_samples = r.Integer(v, key);
    else if (key == "robot_mask_dilate_px") c.robot_mask_dilate_px = r.Integer(v, key);
    else if (key == "video_frames") c.video_frames = r.Integer(v, key);
    else if (key == "seed") {
      c.seed = r.WholeNumber(v, key);
    } else if (key == "psi_scale") {
      if (!v.IsSequence() || v.size() != static_cast<std::size_t>(twin::kPsiSize)) {
        r.Fail(key, "must be a list of " + std::to_string(twin::kPsiSize) + " numbers");
      }
      for (int i = 0; i < twin::kPsiSize; ++i) c.psi_scale[i] = r.Number(v[i], key + "[" + std::to_string(i) + "]");
    } else if (key == "cvae") {
      r.RequireMap(v, key);
      for (const auto& e : v) {
        const std::string k = r.Key(e.first, key), full = "cvae." + k;
        if (k == "hidden") c.cvae.hidden = r.Integer(e.second, full);
        else if (k == "layers") c.cvae.layers = r.Integer(e.second, full);
        else if (k == "latent") c.cvae.latent = r.Integer(e.second, full);
        else if (k == "kl_weight") c.cvae.kl_weight = r.Number(e.second, full);
        else if (k == "epochs") c.cvae.epochs = r.Integer(e.second, full);
        else if (k == "batch") c.cvae.batch = r.Integer(e.second, full);
        else if (k == "learning_rate") c.cvae.learning_rate = r.Number(e.second, full);
        else r.Unknown(full);
      }
    } else if (key == "augment") {
      r.RequireMap(v, key);
      for (const auto& e : v) {
        const std::string k = r.Key(e.first, key), full = "augment." + k;
        if (k == "copies") c.augment.copies = r.Integer(e.second, full);
        else if (k == "salt_pepper_fraction") c.augment.salt_pepper_fraction = r.Number(e.second, full);
        else if (k == "crop_fraction") c.augment.crop_fraction = r.Number(e.second, full);
        else if (k == "blur_sigma_px") c.augment.blur_sigma_px = r.Number(e.second, full);
        else if (k == "flips") c.augment.flips = r.Bool(e.second, full);
        else r.Unknown(full);
      }
    } else {
      r.Unknown(key);
    }
  }
  std::string why;
  if (!c.IsValid(&why)) throw std::invalid_argument(r.file() + ": " + why);
  return c;
}

}  // namespace whirl::learner
