#pragma once
/// @file A prior's files: prior.yaml (written by `whirl prior`, read by `whirl dry-run` and the
/// learner; docs/file-formats.md) and a demonstration's files (detections.jsonl and depth PNGs).

#include <filesystem>

#include "whirl/prior/prior.h"
#include "whirl/twin/action.h"

namespace whirl::prior {

/// `dir`/%06d.png: how depth (and colour) frames of a video are named by frame index.
std::filesystem::path FramePath(const std::filesystem::path& dir, int frame);

/// ExtractHumanPrior on files: detections.jsonl, a folder of 16-bit depth PNGs (mm, aligned to
/// the colour camera) named by FramePath, the colour camera's camera.yaml and calibration.yaml
/// (X_BC; its image size must match camera.yaml). A missing or unreadable depth frame is an
/// error naming the PNG and the detections line that needs it.
HumanPrior ExtractHumanPriorFromFiles(const std::filesystem::path& detections_jsonl,
                                      const std::filesystem::path& depth_dir,
                                      const std::filesystem::path& camera_yaml,
                                      const std::filesystem::path& calibration_yaml,
                                      const PriorOptions& options = {});

/// prior.yaml: `psi` (13 numbers, what the learner reads) and its named parts `w_interaction`,
/// `w_mid`, `w_end` (m, B), `yaw_pitch_roll` (rad), `gripper` (0 or 1), and `t_interaction`,
/// `t_end` (s), `frame_interaction`, `frame_end`, `hand` ("L"/"R"). Written through a temporary
/// and a rename; throws std::runtime_error when it cannot be written.
void SavePriorYaml(const HumanPrior& prior, const std::filesystem::path& path);

/// Ψ from prior.yaml's `psi`. The named parts, where present, must agree with it (within 1e-9),
/// so that an edit to one of them is not silently ignored. Throws std::invalid_argument naming the
/// file and the field.
twin::Psi LoadPriorPsi(const std::filesystem::path& path);

}  // namespace whirl::prior
