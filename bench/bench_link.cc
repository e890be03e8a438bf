// The Stretch link on loopback (docs/robot-link.md, "Measured"): the overhead of one episode
// through LinkRobot beyond the robot's own motion (a 30-point trajectory, 40 frames of 640x480
// colour + depth, PNG), and the state stream's rate and jitter. The robot side is a RobotServer
// in this process with a backend whose motion takes a set wall time and whose frames are a
// rendered kitchen view, encoded once; the client is the learner's LinkRobot.
//
//   bench/bench_link [--episodes 20] [--motion-s 2] [--state-s 10] [--json OUT]

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "link_backend.h"
#include "whirl/link/client.h"
#include "whirl/link/server.h"
#include "whirl/link/twin_wire.h"
#include "whirl/sim/kitchen_view.h"
#include "whirl/sim/task.h"
#include "whirl/twin/robot.h"
#include "whirl/twin/scene.h"
#include "whirl/twin/screen.h"

namespace {

using namespace whirl;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

struct Stats {
  double median = 0, p95 = 0, max = 0, mean = 0, stddev = 0;
};
Stats Summarise(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  Stats s;
  s.median = v[v.size() / 2];
  s.p95 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.95 * (v.size() - 1) + 0.5))];
  s.max = v.back();
  for (double x : v) s.mean += x / v.size();
  for (double x : v) s.stddev += (x - s.mean) * (x - s.mean) / v.size();
  s.stddev = std::sqrt(s.stddev);
  return s;
}

// A 30-point trajectory the screen passes (an empty scene): the lift up 3 cm from the start.
twin::Trajectory LiftTrajectory(const twin::RobotModel& robot, const Eigen::VectorXd& q0, int points, double motion_s) {
  twin::Trajectory t;
  const int lift = robot.joints()[robot.JointIndex("joint_lift")].q_index;
  for (int i = 0; i < points; ++i) {
    twin::TrajectoryStep s;
    s.t_s = motion_s * i / (points - 1);
    s.q = q0;
    s.q[lift] += 0.03 * i / (points - 1);
    t.steps.push_back(s);
  }
  return t;
}

// Each episode's wall time through LinkRobot minus the robot's motion time (ms).
std::vector<double> EpisodeOverheads(link::LinkRobot& robot, const twin::ScreenedTrajectory& t, int episodes,
                                     int frames, double motion_s) {
  std::vector<double> overhead_ms;
  for (int e = 0; e < episodes; ++e) {
    const auto a = Clock::now();
    const twin::RobotVideo v = robot.Execute(t, e);
    const auto b = Clock::now();
    if (static_cast<int>(v.colour.size()) != frames) {
      throw std::runtime_error("episode " + std::to_string(e) + " gave " + std::to_string(v.colour.size()) + " frames");
    }
    overhead_ms.push_back(1e3 * (Seconds(a, b) - motion_s));
  }
  return overhead_ms;
}

// The intervals between state messages (ms) as a client sees them for `seconds`.
std::vector<double> StateIntervals(const link::ClientOptions& options, double seconds) {
  std::vector<double> gaps_ms;
  link::LinkClient client(options);
  client.Connect();
  double last = -1;
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  client.WaitForState(
      [&](const link::RobotState&) {
        const double now = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
        if (last >= 0) gaps_ms.push_back(1e3 * (now - last));
        last = now;
        return Clock::now() > until;
      },
      seconds + 5);
  return gaps_ms;
}

struct Options {
  int episodes = 20, frames = 40, points = 30;
  double motion_s = 2.0, state_s = 10.0;
  double scale = 1.0;  // of the task camera's 640x480: 0.25 is the episodes' 160x120
  std::string json_out;
};

int Run(const Options& o) {
  const sim::Task task = sim::LoadTaskYaml(std::string(WHIRL_SOURCE_DIR) + "/assets/tasks/drawer_a.yaml");
  const twin::RobotModel robot = twin::RobotModel::LoadUrdf(task.robot_urdf);
  const Eigen::VectorXd q0 = sim::StartPositions(task, robot);
  // A realistic frame: the kitchen with the robot, at `scale` of 640x480, with the D415's noise.
  const sim::SimKitchenView view(task, robot, o.scale);
  const sim::RgbdFrame f = view.Render(sim::KitchenPositions(task, task.object_start), &q0, sim::RgbdOptions{});
  const std::string colour = link::EncodePng(f.colour_bgr), depth = link::EncodePng(f.depth_mm);
  std::printf("frame: %dx%d, colour PNG %zu kB, depth PNG %zu kB\n", f.colour_bgr.cols, f.colour_bgr.rows,
              colour.size() / 1000, depth.size() / 1000);

  // The learner's CPU for a frame pair of the result: both PNGs decoded (median of 50).
  std::vector<double> decode_ms;
  for (int i = 0; i < 50; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const cv::Mat c = link::DecodePng(colour, CV_8UC3, "colour"), d = link::DecodePng(depth, CV_16UC1, "depth");
    decode_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (c.empty() || d.empty()) throw std::runtime_error("a frame does not decode");
  }
  std::sort(decode_ms.begin(), decode_ms.end());
  std::printf("decoding a frame pair (colour + depth PNG): median %.2f ms\n", decode_ms[decode_ms.size() / 2]);

  bench::TimedBackend backend(link::DescribeModel(robot, link::CameraInfoJson(view.camera())),
                              link::WirePositions(robot, q0, false), colour, depth, o.frames, o.motion_s);
  const bench::ServerThread server(backend);

  const twin::Scene scene = twin::Scene::FromPoints({}, twin::SceneOptions{});
  const twin::Screen screen(robot, scene);
  twin::Verdict verdict;
  const auto screened = twin::SafetyFilter(screen).Check(LiftTrajectory(robot, q0, o.points, o.motion_s), &verdict);
  if (!screened) throw std::runtime_error("the benchmark's trajectory fails the screen: " + verdict.detail);
  link::ClientOptions co;
  co.connect = server.endpoint();
  link::LinkRobot link_robot(robot, co);
  const Stats e = Summarise(EpisodeOverheads(link_robot, *screened, o.episodes, o.frames, o.motion_s));
  std::printf("episode overhead beyond %.1f s of motion (%d points, %d frames): median %.1f ms, p95 %.1f, max %.1f (%d episodes)\n",
              o.motion_s, o.points, o.frames, e.median, e.p95, e.max, o.episodes);
  const std::vector<double> gaps = StateIntervals(co, o.state_s);
  const Stats g = Summarise(gaps);
  std::printf("state stream: %.1f Hz; interval mean %.2f ms, stddev %.2f, p95 %.2f, max %.2f (%zu intervals)\n",
              1e3 / g.mean, g.mean, g.stddev, g.p95, g.max, gaps.size());
  if (!o.json_out.empty()) {
    const nlohmann::json j = {
        {"command", "bench/bench_link --episodes " + std::to_string(o.episodes)},
        {"colour_png_bytes", colour.size()},
        {"depth_png_bytes", depth.size()},
        {"overhead_ms", {{"median", e.median}, {"p95", e.p95}, {"max", e.max}}},
        {"state", {{"hz", 1e3 / g.mean}, {"mean_ms", g.mean}, {"stddev_ms", g.stddev}, {"p95_ms", g.p95}, {"max_ms", g.max}}}};
    std::ofstream(o.json_out) << j.dump(2) << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The Stretch link's overhead and state stream on loopback"};
  Options o;
  app.add_option("--episodes", o.episodes)->capture_default_str();
  app.add_option("--frames", o.frames)->capture_default_str();
  app.add_option("--points", o.points)->capture_default_str();
  app.add_option("--motion-s", o.motion_s, "The robot's own motion time per episode")->capture_default_str();
  app.add_option("--state-s", o.state_s, "How long to record the state stream")->capture_default_str();
  app.add_option("--scale", o.scale, "The frames' size, of the task camera's 640x480 (0.25: the episodes' 160x120)")
      ->check(CLI::Range(0.05, 1.0))
      ->capture_default_str();
  app.add_option("--json", o.json_out);
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_link: %s\n", e.what());
    return 1;
  }
}
