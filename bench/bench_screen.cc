/// @file The screen's cost on a kitchen-sized scene: a 640x480 depth frame of the synthetic
/// kitchen lifted into B and voxelised at 2 cm, the default Stretch, and 30-sample batches of
/// residuals around a drawer-like prior. Reports µs per configuration (self + scene collision,
/// and each part alone) and samples per second for whole batches (trajectory + screen).
/// Run: build/bench/bench_screen [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]

#include <benchmark/benchmark.h>

#include "screen_kitchen.h"

namespace {

using namespace whirl;

using Setup = bench::ScreenKitchen;

Setup& Get() {
  static Setup setup;
  return setup;
}

void BM_ForwardKinematics(benchmark::State& state) {
  Setup& s = Get();
  std::vector<Pose> X(s.robot.links().size());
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

// Each half alone, FK included.
void BM_SelfCollision(benchmark::State& state) {
  Setup& s = Get();
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(s.screen->CheckSelfCollision(s.steps[i++ % s.steps.size()].q));
}
BENCHMARK(BM_SelfCollision)->Unit(benchmark::kMicrosecond);

void BM_SceneCollision(benchmark::State& state) {
  Setup& s = Get();
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % s.steps.size();
    benchmark::DoNotOptimize(s.screen->CheckSceneCollision(s.steps[k].q, &s.steps[k], s.step_w_int[k]));
  }
}
BENCHMARK(BM_SceneCollision)->Unit(benchmark::kMicrosecond);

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
  Setup& s = Get();
  for (auto _ : state) {
    benchmark::DoNotOptimize(twin::Scene::FromPoints(s.cloud.points, {}, &s.robot, &s.q0));
  }
}
BENCHMARK(BM_SceneFromCloud)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
