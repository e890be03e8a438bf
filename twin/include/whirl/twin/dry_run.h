#pragma once
/// @file A dry run (`whirl dry-run`; docs/twin.md): samples screened in the twin of a kitchen
/// before any reaches the robot — the scene read back from the file `whirl scene` wrote, samples
/// read from samples.jsonl or drawn around a prior, and one verdict line per sample.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "whirl/calibration/point_cloud.h"
#include "whirl/twin/action.h"
#include "whirl/twin/config.h"
#include "whirl/twin/scene.h"
#include "whirl/twin/screen.h"

namespace whirl::twin {

/// The scene of a scene file (`cloud`, read from `scene_path`): every point kept (the file is
/// already filtered, floor band included), at the voxel edge the file records. Throws
/// std::invalid_argument naming both files when `config` (read from `config_path`) asks for
/// another scene.resolution_m.
Scene SceneForDryRun(const calibration::PointCloud& cloud, const std::string& scene_path,
                     const DryRunConfig& config, const std::string& config_path);

/// samples.jsonl: one {"psi": [13 numbers]} per line. Throws std::invalid_argument naming the
/// file and line for a missing file, a bad line or no samples.
std::vector<Psi> ReadSamplesJsonl(const std::filesystem::path& path);

/// `count` samples Ψ + ΔΨ around `center`, ΔΨ_k ~ N(0, (sigma_k · DefaultPsiScale()_k)²), from
/// `seed`. `sigma` holds one number (for every index) or kPsiSize. Throws std::invalid_argument
/// for another count of sigmas or count < 1.
std::vector<Psi> ResidualsAround(const Psi& center, std::vector<double> sigma, int count,
                                 std::uint64_t seed);

/// verdicts.jsonl's line for sample `index` (no newline): index, ok, reason, step, link, the
/// obstacle (to 0.1 mm: the scene's points are float32) and the detail when there are.
std::string VerdictJsonLine(std::size_t index, const Verdict& verdict);

}  // namespace whirl::twin
