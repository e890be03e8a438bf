#pragma once
/// @file The simulated 100DOH detector and FrankMocap run on a recording made through the link
/// (`whirl record --connect` against `whirl sim serve`, the person demonstrating): what a lab
/// does with the real detector on a real recording (docs/live-training.md). Each recorded frame
/// that showed the simulated demonstration names it (frames.jsonl's "sim": {"demo_frame",
/// "demo_seed"}); its detections are the simulated detector's for that demonstration frame,
/// renumbered to the recording's frame and time. A frame without the demonstration has no hands.

#include <filesystem>

#include "whirl/prior/detections.h"
#include "whirl/sim/human_demo.h"
#include "whirl/sim/task.h"

namespace whirl::sim {

/// Reads `recording`/frames.jsonl. Throws std::invalid_argument naming the file and line for a
/// malformed line, a demonstration of another task or two seeds in one recording.
prior::Detections DetectRecording(const Task& task, const std::filesystem::path& recording,
                                  SimHumanOptions options = {});

}  // namespace whirl::sim
