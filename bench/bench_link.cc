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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The Stretch link's overhead and state stream on loopback"};
  int episodes = 20, frames = 40, points = 30;
  double motion_s = 2.0, state_s = 10.0;
  std::string json_out;
  app.add_option("--episodes", episodes)->capture_default_str();
  app.add_option("--frames", frames)->capture_default_str();
  app.add_option("--points", points)->capture_default_str();
  app.add_option("--motion-s", motion_s, "The robot's own motion time per episode")->capture_default_str();
  app.add_option("--state-s", state_s, "How long to record the state stream")->capture_default_str();
  app.add_option("--json", json_out);
  CLI11_PARSE(app, argc, argv);

  const sim::Task task = sim::LoadTaskYaml(std::string(WHIRL_SOURCE_DIR) + "/assets/tasks/drawer_a.yaml");
  const twin::RobotModel robot = twin::RobotModel::LoadUrdf(task.robot_urdf);
  const Eigen::VectorXd q0 = sim::StartPositions(task, robot);
  // A realistic frame: the kitchen with the robot, at the full 640x480, with the D415's noise.
  const sim::SimKitchenView view(task, robot, 1.0);
  const sim::RgbdFrame f = view.Render(sim::KitchenPositions(task, task.object_start), &q0, sim::RgbdOptions{});
  const std::string colour = link::EncodePng(f.colour_bgr), depth = link::EncodePng(f.depth_mm);
  std::printf("frame: %dx%d, colour PNG %zu kB, depth PNG %zu kB\n", f.colour_bgr.cols, f.colour_bgr.rows,
              colour.size() / 1000, depth.size() / 1000);

  bench::TimedBackend backend(link::DescribeModel(robot, link::CameraInfoJson(view.camera())),
                       link::WirePositions(robot, q0, false), colour, depth, frames, motion_s);
  link::ServerOptions so;
  so.bind = "tcp://127.0.0.1:0";
  so.state_port = 0;
  link::RobotServer server(backend, so);
  std::atomic<bool> quit{false};
  std::thread serving([&] { server.Run(quit); });

  // A 30-point trajectory the screen passes (an empty scene): the lift up 3 cm from the start.
  const twin::Scene scene = twin::Scene::FromPoints({}, twin::SceneOptions{});
  const twin::Screen screen(robot, scene);
  const twin::SafetyFilter filter(screen);
  twin::Trajectory t;
  const int lift = robot.joints()[robot.JointIndex("joint_lift")].q_index;
  for (int i = 0; i < points; ++i) {
    twin::TrajectoryStep s;
    s.t_s = motion_s * i / (points - 1);
    s.q = q0;
    s.q[lift] += 0.03 * i / (points - 1);
    t.steps.push_back(s);
  }
  twin::Verdict verdict;
  const auto screened = filter.Check(t, &verdict);
  if (!screened) {
    std::fprintf(stderr, "bench_link: the benchmark's trajectory fails the screen: %s\n", verdict.detail.c_str());
    return 1;
  }
  link::ClientOptions co;
  co.connect = server.command_endpoint();
  link::LinkRobot link_robot(robot, co);

  std::vector<double> overhead_ms;
  for (int e = 0; e < episodes; ++e) {
    const auto a = Clock::now();
    const twin::RobotVideo v = link_robot.Execute(*screened, e);
    const auto b = Clock::now();
    if (static_cast<int>(v.colour.size()) != frames) {
      std::fprintf(stderr, "bench_link: episode %d gave %zu frames\n", e, v.colour.size());
      return 1;
    }
    overhead_ms.push_back(1e3 * (Seconds(a, b) - motion_s));
  }
  const Stats o = Summarise(overhead_ms);
  std::printf("episode overhead beyond %.1f s of motion (%d points, %d frames): median %.1f ms, p95 %.1f, max %.1f (%d episodes)\n",
              motion_s, points, frames, o.median, o.p95, o.max, episodes);

  // The state stream, idle, as a client sees it.
  std::vector<double> gaps_ms;
  {
    link::ClientOptions watch = co;
    link::LinkClient client(watch);
    client.Connect();
    double last = -1;
    const auto until = Clock::now() + std::chrono::duration<double>(state_s);
    client.WaitForState(
        [&](const link::RobotState&) {
          const double now = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
          if (last >= 0) gaps_ms.push_back(1e3 * (now - last));
          last = now;
          return Clock::now() > until;
        },
        state_s + 5);
  }
  const Stats g = Summarise(gaps_ms);
  std::printf("state stream: %.1f Hz; interval mean %.2f ms, stddev %.2f, p95 %.2f, max %.2f (%zu intervals)\n",
              1e3 / g.mean, g.mean, g.stddev, g.p95, g.max, gaps_ms.size());

  quit = true;
  serving.join();
  if (!json_out.empty()) {
    nlohmann::json j = {{"command", "bench/bench_link --episodes " + std::to_string(episodes)},
                        {"colour_png_bytes", colour.size()},
                        {"depth_png_bytes", depth.size()},
                        {"overhead_ms", {{"median", o.median}, {"p95", o.p95}, {"max", o.max}}},
                        {"state", {{"hz", 1e3 / g.mean}, {"mean_ms", g.mean}, {"stddev_ms", g.stddev}, {"p95_ms", g.p95}, {"max_ms", g.max}}}};
    std::ofstream(json_out) << j.dump(2) << "\n";
  }
  return 0;
}
