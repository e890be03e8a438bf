#pragma once
/// @file A calibration dataset folder (docs/file-formats.md, "The calibration dataset folder"):
/// `camera.yaml`, `tag.yaml` and `samples.jsonl`, one line per robot pose with the colour image,
/// the pose X_BM of the tag's mount link in the base frame B as the robot reported it, and
/// optionally an aligned depth frame.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "whirl/calibration/camera_model.h"
#include "whirl/calibration/tag_detector.h"
#include "whirl/common/pose.h"

namespace whirl::calibration {

/// A measured mount offset X_MT with its 1σ uncertainty (per axis).
struct MountPrior {
  Pose X_MT;
  double stddev_m = 0.0;
  double stddev_rad = 0.0;
};

struct TagConfig {
  TagFamily family = TagFamily::kTag36h11;
  /// Edge of the black square (m).
  double size_m = 0.0;
  /// The id of the tag on the mount link (tag.yaml `ids` holds exactly one).
  int id = 0;
  std::string mount_link;
  std::optional<MountPrior> X_MT_prior;
};

struct CalibrationSample {
  std::filesystem::path image;
  std::optional<std::filesystem::path> depth;
  Pose X_BM;
  /// 1-based line of samples.jsonl, for messages.
  int line = 0;
};

struct CalibrationDataset {
  std::filesystem::path folder;
  CameraModel camera;
  TagConfig tag;
  std::vector<CalibrationSample> samples;
};

/// Reads tag.yaml; throws std::invalid_argument naming the file and field at fault.
TagConfig LoadTagYaml(const std::filesystem::path& path);
void SaveTagYaml(const TagConfig& tag, const std::filesystem::path& path);

/// Reads a dataset folder. Image and depth paths are resolved against the folder; a missing file
/// is an error naming samples.jsonl's line. Throws std::invalid_argument.
CalibrationDataset LoadCalibrationDataset(const std::filesystem::path& folder);

/// One samples.jsonl line (docs/file-formats.md), without its newline: image, depth (omitted when
/// empty), X_BM, the joints X_BM was computed from, and `t_s` (the robot's clock) when given.
std::string CalibrationSampleLine(const std::string& image, const std::string& depth, const Pose& X_BM,
                                  const std::map<std::string, double>& joints, std::optional<double> t_s = {});

/// Depth units of the dataset's depth PNGs (uint16 millimetres).
inline constexpr double kDatasetDepthScaleMPerUnit = 0.001;

}  // namespace whirl::calibration
