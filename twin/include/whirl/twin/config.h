#pragma once
/// @file The dry-run's configuration in one YAML file (assets/config/screen.yaml lists every key
/// with its default): `scene:` (SceneOptions), `trajectory:` (TrajectoryOptions, `speeds:` by
/// joint name), `screen:` (ScreenOptions: `workspace_min`/`workspace_max` in B, clearances,
/// contact radius, `max_speeds:` by joint name). A key not named keeps its default; an unknown
/// key or a bad value is an error naming the file and the key.

#include <filesystem>
#include <set>
#include <string>

#include "whirl/twin/scene.h"
#include "whirl/twin/screen.h"
#include "whirl/twin/trajectory.h"

namespace whirl::twin {

struct DryRunConfig {
  SceneOptions scene;
  TrajectoryOptions trajectory;
  ScreenOptions screen;
  /// The keys the file named ("scene.resolution_m", ...); the others kept their defaults.
  std::set<std::string> given;
};

DryRunConfig LoadDryRunConfigYaml(const std::filesystem::path& path);

}  // namespace whirl::twin
