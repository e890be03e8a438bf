#include "whirl/sim/recording_detector.h"

#include <memory>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "whirl/live/recorder.h"

namespace whirl::sim {

namespace {

// The demonstration frame each recorded frame showed (nullopt: none), from the lines' "sim" fields.
struct DemoFrame {
  std::optional<int> frame;
  std::uint64_t seed = 0;
};

std::vector<DemoFrame> DemoFrames(const Task& task, const std::vector<live::RecordedFrameLine>& lines) {
  std::vector<DemoFrame> out;
  for (const live::RecordedFrameLine& line : lines) {
    DemoFrame d;
    try {
      const nlohmann::json& sim = line.extra.value("sim", nlohmann::json::object());
      if (sim.contains("demo_frame")) {
        if (sim.at("task").get<std::string>() != task.name) {
          throw std::invalid_argument("a demonstration of task '" + sim["task"].get<std::string>() + "', not of '" +
                                      task.name + "'");
        }
        d.frame = sim.at("demo_frame").get<int>();
        d.seed = sim.at("demo_seed").get<std::uint64_t>();
        if (!out.empty() && out.back().frame && out.back().seed != d.seed) {
          throw std::invalid_argument("a second demonstration (seed " + std::to_string(d.seed) + ") in one recording");
        }
      }
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument(line.where + ": field 'sim': " + e.what());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(line.where + ": " + e.what());
    }
    out.push_back(d);
  }
  return out;
}

}  // namespace

prior::Detections DetectRecording(const Task& task, const std::filesystem::path& recording, SimHumanOptions options) {
  const std::vector<live::RecordedFrameLine> lines = live::ReadRecording(recording);
  const std::vector<DemoFrame> demo_frames = DemoFrames(task, lines);
  std::unique_ptr<SimulatedHumanDemo> demo;
  prior::Detections out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    prior::DetectionFrame d;
    if (demo_frames[i].frame) {
      if (!demo) {
        options.seed = demo_frames[i].seed;
        demo = std::make_unique<SimulatedHumanDemo>(task, options);
      }
      d = demo->Frame(*demo_frames[i].frame, false).detections;
    }
    d.frame = lines[i].frame;
    d.t_s = lines[i].t_s;
    out.frames.push_back(std::move(d));
  }
  return out;
}

}  // namespace whirl::sim
