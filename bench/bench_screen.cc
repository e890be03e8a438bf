/// @file The screen's cost on a kitchen-sized scene: a 640x480 depth frame of the synthetic
/// kitchen lifted into B and voxelised at 2 cm, the default Stretch, and 30-sample batches of
/// residuals around a drawer-like prior. Reports µs per configuration (self + scene collision,
/// and each part alone) and samples per second for whole batches (trajectory + screen).
/// Run: build/bench/bench_screen [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]

#include <filesystem>
#include <random>

#include <benchmark/benchmark.h>

#include "whirl/calibration/depth_lifting.h"
#include "whirl/calibration/synthetic_dataset.h"
#include "whirl/twin/screen.h"

namespace {

using namespace whirl;

struct Setup {
  twin::RobotModel robot =
      twin::RobotModel::LoadUrdf(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/stretch/stretch.urdf");
  twin::StretchIk ik{robot};
  Eigen::VectorXd q0;
  std::unique_ptr<twin::Scene> scene;
  std::unique_ptr<twin::Screen> screen;
  std::vector<twin::Psi> batch;
  std::vector<twin::TrajectoryStep> steps;  // every step of the batch's trajectories
  std::vector<Eigen::Vector3d> step_w_int;

  Setup() {
    calibration::SyntheticDatasetOptions o;
    o.poses = 3;
    const auto ds = calibration::GenerateSyntheticDataset(o);
    const calibration::DepthLifter lifter(ds.camera);
    const auto cloud = lifter.Lift(ds.frames[0].depth_mm, ds.X_BC);
    q0 = robot.ZeroPositions();
    q0[robot.joints()[robot.JointIndex("joint_lift")].q_index] = 0.6;
    q0[robot.joints()[robot.JointIndex("joint_arm")].q_index] = 0.1;
    scene = std::make_unique<twin::Scene>(twin::Scene::FromPoints(cloud.points, {}, &robot, &q0));
    screen = std::make_unique<twin::Screen>(robot, *scene);
    std::mt19937_64 rng(1);
    std::normal_distribution<double> n(0, 1);
    const auto scale = twin::DefaultPsiScale();
    twin::Psi prior;
    prior.v = {0.0, -0.8, 0.8, 0.0, -0.7, 0.8, 0.0, -0.65, 0.8, 0, 0, 0, 1};
    for (int i = 0; i < 30; ++i) {
      twin::Psi d;
      for (int k = 0; k < twin::kPsiSize; ++k) d.v[k] = n(rng) * scale[k];
      batch.push_back(prior + d);
      const auto t = twin::MakeTrajectory(robot, ik, q0, batch.back());
      for (const auto& s : t.steps) {
        steps.push_back(s);
        step_w_int.push_back(t.w_interaction);
      }
    }
    std::fprintf(stderr, "scene: %zu points lifted, %d obstacle voxels; %zu configurations in the batch\n",
                 cloud.size(), scene->stats().obstacle_voxels, steps.size());
  }
};

Setup& Get() {
  static Setup setup;
  return setup;
}

void BM_ForwardKinematics(benchmark::State& state) {
  Setup& s = Get();
  std::vector<twin::Pose> X(s.robot.links().size());
  size_t i = 0;
  for (auto _ : state) {
    s.robot.ForwardKinematics(s.steps[i++ % s.steps.size()].q, &X);
    benchmark::DoNotOptimize(X.data());
  }
}
BENCHMARK(BM_ForwardKinematics);

// Self and scene collision of one configuration (FK included): the screen's inner loop.
void BM_CheckConfiguration(benchmark::State& state) {
  Setup& s = Get();
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % s.steps.size();
    benchmark::DoNotOptimize(s.screen->CheckConfiguration(s.steps[k].q, &s.steps[k], s.step_w_int[k]));
  }
  state.counters["us_per_config"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CheckConfiguration)->Unit(benchmark::kMicrosecond);

// The scene part alone, with an empty robot-vs-robot check: an empty scene for comparison.
void BM_CheckConfigurationEmptyScene(benchmark::State& state) {
  Setup& s = Get();
  const twin::Scene empty = twin::Scene::FromPoints({}, {});
  const twin::Screen screen(s.robot, empty);
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % s.steps.size();
    benchmark::DoNotOptimize(screen.CheckConfiguration(s.steps[k].q, &s.steps[k], s.step_w_int[k]));
  }
}
BENCHMARK(BM_CheckConfigurationEmptyScene)->Unit(benchmark::kMicrosecond);

// A 30-sample batch: trajectory from Ψ and the whole screen, as dry-run and the learner do it.
void BM_ScreenBatch30(benchmark::State& state) {
  Setup& s = Get();
  for (auto _ : state) {
    int ok = 0;
    for (const auto& psi : s.batch) ok += s.screen->Check(twin::MakeTrajectory(s.robot, s.ik, s.q0, psi)).ok;
    benchmark::DoNotOptimize(ok);
  }
  state.counters["samples_per_s"] = benchmark::Counter(30.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScreenBatch30)->Unit(benchmark::kMillisecond);

void BM_TrajectoriesOnly30(benchmark::State& state) {
  Setup& s = Get();
  for (auto _ : state) {
    for (const auto& psi : s.batch) benchmark::DoNotOptimize(twin::MakeTrajectory(s.robot, s.ik, s.q0, psi));
  }
}
BENCHMARK(BM_TrajectoriesOnly30)->Unit(benchmark::kMillisecond);

void BM_SceneFromCloud(benchmark::State& state) {
  calibration::SyntheticDatasetOptions o;
  o.poses = 3;
  const auto ds = calibration::GenerateSyntheticDataset(o);
  const auto cloud = calibration::DepthLifter(ds.camera).Lift(ds.frames[0].depth_mm, ds.X_BC);
  Setup& s = Get();
  for (auto _ : state) {
    benchmark::DoNotOptimize(twin::Scene::FromPoints(cloud.points, {}, &s.robot, &s.q0));
  }
}
BENCHMARK(BM_SceneFromCloud)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
