#include "whirl/sim/recording_detector.h"

#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "whirl/common/json_lines.h"

namespace whirl::sim {

namespace {

struct RecordedFrame {
  int frame = 0;
  double t_s = 0.0;
  std::optional<int> demo_frame;
  std::uint64_t demo_seed = 0;
};

std::vector<RecordedFrame> ReadRecordedFrames(const Task& task, const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot read (not a `whirl record` folder?)");
  std::vector<RecordedFrame> out;
  ForEachJsonLine(in, file.string(), [&](const nlohmann::json& j, const JsonLine& line) {
    RecordedFrame f;
    f.frame = j.at("frame").get<int>();
    f.t_s = j.at("t").get<double>();
    if (j.contains("sim") && j["sim"].contains("demo_frame")) {
      const nlohmann::json& s = j["sim"];
      if (s.at("task").get<std::string>() != task.name) {
        throw std::invalid_argument(line.where + ": a demonstration of task '" + s["task"].get<std::string>() +
                                    "', not of '" + task.name + "'");
      }
      f.demo_frame = s.at("demo_frame").get<int>();
      f.demo_seed = s.at("demo_seed").get<std::uint64_t>();
      if (!out.empty() && out.back().demo_frame && out.back().demo_seed != f.demo_seed) {
        throw std::invalid_argument(line.where + ": a second demonstration (seed " + std::to_string(f.demo_seed) +
                                    ") in one recording");
      }
    }
    out.push_back(f);
  });
  if (out.empty()) throw std::invalid_argument(file.string() + ": no frame recorded");
  return out;
}

}  // namespace

prior::Detections DetectRecording(const Task& task, const std::filesystem::path& recording, SimHumanOptions options) {
  const std::vector<RecordedFrame> frames = ReadRecordedFrames(task, recording / "frames.jsonl");
  std::unique_ptr<SimulatedHumanDemo> demo;
  prior::Detections out;
  for (const RecordedFrame& f : frames) {
    prior::DetectionFrame d;
    if (f.demo_frame) {
      if (!demo) {
        options.seed = f.demo_seed;
        demo = std::make_unique<SimulatedHumanDemo>(task, options);
      }
      d = demo->Frame(*f.demo_frame, false).detections;
    }
    d.frame = f.frame;
    d.t_s = f.t_s;
    out.frames.push_back(std::move(d));
  }
  return out;
}

}  // namespace whirl::sim
