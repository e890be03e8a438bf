/// @file The simulated RGB-D camera's render time: the Stretch (16 links) in front of a kitchen
/// of 40 boxes (cabinets, drawers, handles, walls, floor) with one AprilTag, at 160x120 and
/// 640x480, one thread, depth noise on. Targets (issue 4): 20 ms and 200 ms.
/// Run: build/bench/bench_rgbd [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]

#include <filesystem>
#include <random>

#include <benchmark/benchmark.h>

#include "whirl/sim/rgbd_camera.h"

namespace {

using namespace whirl;

struct Scene {
  std::vector<twin::RenderShape> shapes;
  std::vector<sim::RenderTag> tags;
  Scene() {
    const auto robot =
        twin::RobotModel::LoadUrdf(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/stretch/stretch.urdf");
    Eigen::VectorXd q = robot.ZeroPositions();
    q[robot.joints()[robot.JointIndex("joint_lift")].q_index] = 0.6;
    q[robot.joints()[robot.JointIndex("joint_arm")].q_index] = 0.3;
    shapes = twin::ShapesOf(robot, q, Pose::Identity(), 1, {60, 60, 60});
    auto box = [&](Eigen::Vector3d size, Eigen::Vector3d c, std::uint16_t label) {
      twin::RenderShape s;
      s.shape.kind = twin::CollisionShape::Kind::kBox;
      s.shape.size = size;
      s.X_WL.translation() = c;
      s.label = label;
      s.colour_bgr = {static_cast<uchar>(100 + 3 * label), 150, 190};
      shapes.push_back(s);
    };
    box({6, 6, 0.02}, {0, 0, -0.01}, 2);     // floor
    box({6, 0.02, 2.5}, {0, -1.6, 1.25}, 3);  // wall behind the cabinets
    for (int i = 0; i < 6; ++i) {
      const double x = -1.2 + 0.45 * i;
      box({0.44, 0.55, 0.85}, {x, -1.25, 0.425}, static_cast<std::uint16_t>(4 + i));         // carcass
      box({0.40, 0.02, 0.18}, {x, -0.97, 0.74}, static_cast<std::uint16_t>(10 + i));          // drawer
      box({0.12, 0.03, 0.02}, {x, -0.95, 0.74}, static_cast<std::uint16_t>(16 + i));          // handle
      box({0.40, 0.02, 0.55}, {x, -0.97, 0.35}, static_cast<std::uint16_t>(22 + i));          // door
      box({0.02, 0.03, 0.12}, {x + 0.15, -0.95, 0.45}, static_cast<std::uint16_t>(28 + i));   // knob
    }
    box({2.8, 0.6, 0.04}, {0.1, -1.25, 0.87}, 34);  // counter top
    sim::RenderTag tag;
    tag.size_m = 0.05;
    tag.X_WT.translation() = Eigen::Vector3d(0.0, -0.7, 0.8);
    tag.X_WT.linear() << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // facing +y
    tag.label = 35;
    tags.push_back(tag);
  }
};

calibration::CameraModel Camera(int width) {
  calibration::CameraModel c;
  const double s = width / 640.0;
  c.width_px = width;
  c.height_px = width * 3 / 4;
  c.fx_px = c.fy_px = 615 * s;
  c.cx_px = 319.5 * s;
  c.cy_px = 239.5 * s;
  c.distortion = {0.11, -0.22, 0.0008, -0.0006, 0.09};
  return c;
}

void BM_Render(benchmark::State& state) {
  static const Scene scene;
  Pose X_WC = Pose::Identity();
  // A tripod 1.4 m to the side, looking at the workspace.
  const Eigen::Vector3d eye(1.3, 0.3, 1.3), target(0.0, -0.9, 0.7);
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  X_WC.linear() << x, z.cross(x), z;
  X_WC.translation() = eye;
  const sim::SimulatedRgbdCamera cam(Camera(static_cast<int>(state.range(0))), X_WC);
  sim::RgbdOptions o;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cam.Render(scene.shapes, scene.tags, o));
    ++o.seed;
  }
  state.SetLabel(std::to_string(scene.shapes.size()) + " shapes");
}
BENCHMARK(BM_Render)->Arg(160)->Arg(640)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
