#include "whirl/live/recorder.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "whirl/common/file_io.h"
#include "whirl/common/json_lines.h"

namespace whirl::live {

bool RecordOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& s) {
    if (why != nullptr) *why = s;
    return false;
  };
  if (!(fps > 0 && fps <= 90)) return fail("fps must be in (0, 90]");
  if (!(max_seconds >= 0)) return fail("max_seconds must be >= 0");
  return true;
}

namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// One frame on disk: its images first, then its line.
void WriteFrame(const std::filesystem::path& folder, int index, const LiveFrame& f, double t0_s,
                std::ofstream& list) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", index);
  WriteBinaryFileAtomically(folder / "frames" / name, f.colour_png);
  if (!f.depth_png.empty()) WriteBinaryFileAtomically(folder / "depth" / name, f.depth_png);
  nlohmann::ordered_json j;
  j["frame"] = index;
  j["t"] = f.t_s - t0_s;
  j["image"] = std::string("frames/") + name;
  j["depth"] = f.depth_png.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(std::string("depth/") + name);
  j["joints"] = f.joints;
  for (auto it = f.extra.begin(); it != f.extra.end(); ++it) j[it.key()] = it.value();
  list << j.dump() << "\n";
  list.flush();
  if (!list) throw std::runtime_error((folder / "frames.jsonl").string() + ": write failed");
}

}  // namespace

std::vector<RecordedFrameLine> ReadRecording(const std::filesystem::path& folder) {
  const std::filesystem::path file = folder / "frames.jsonl";
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot read (not a `whirl record` folder?)");
  std::vector<RecordedFrameLine> out;
  ForEachJsonLine(in, file.string(), [&](const nlohmann::json& j, const JsonLine& line) {
    RecordedFrameLine f;
    f.frame = j.at("frame").get<int>();
    f.t_s = j.at("t").get<double>();
    f.image = folder / j.at("image").get<std::string>();
    if (j.contains("sim")) f.extra["sim"] = j["sim"];
    f.where = line.where;
    out.push_back(std::move(f));
  });
  if (out.empty()) throw std::invalid_argument(file.string() + ": no frame recorded");
  return out;
}

RecordSummary RecordVideo(link::LinkRobot& robot, const twin::RobotModel& model, const std::filesystem::path& folder,
                          const RecordOptions& options, const std::atomic<bool>& stop,
                          const std::function<void(const std::string&)>& log) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("record: " + why);
  if (std::filesystem::exists(folder)) {
    throw std::invalid_argument(folder.string() + ": exists already; choose another folder (nothing is overwritten)");
  }
  std::filesystem::create_directories(folder / "frames");
  std::filesystem::create_directories(folder / "depth");
  calibration::SaveCameraYaml(robot.capture_camera(), folder / "camera.yaml");
  std::ofstream list(folder / "frames.jsonl");
  if (!list) throw std::runtime_error((folder / "frames.jsonl").string() + ": cannot open for writing");
  const auto start = std::chrono::steady_clock::now();
  const double period = 1.0 / options.fps;
  RecordSummary s;
  double t0 = 0.0, next_log = 1.0;
  while (!stop.load() && (options.max_seconds <= 0 || Seconds(start) < options.max_seconds)) {
    const LiveFrame f = CaptureFrame(robot, model);
    if (s.frames == 0) t0 = f.t_s;
    WriteFrame(folder, s.frames, f, t0, list);
    ++s.frames;
    s.seconds = Seconds(start);
    if (log && s.seconds >= next_log) {
      char buf[96];
      std::snprintf(buf, sizeof(buf), "%d frames in %.0f s (%.1f per s)", s.frames, s.seconds, s.frames / s.seconds);
      log(buf);
      next_log += 1.0;
    }
    const double wait = s.frames * period - Seconds(start);
    if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  }
  s.seconds = Seconds(start);
  s.rate_hz = s.seconds > 0 ? s.frames / s.seconds : 0.0;
  char summary[256];
  std::snprintf(summary, sizeof(summary),
                "# whirl record: ended cleanly\nframes: %d\nseconds: %.3f\nrate_hz: %.3f\nfps_asked: %.3f\n",
                s.frames, s.seconds, s.rate_hz, options.fps);
  WriteTextFileAtomically(folder / "recording.yaml", summary);
  return s;
}

}  // namespace whirl::live
