/// @file The kitchen physics' cost (docs/simulated-kitchen.md, "Physics"): whole episodes of the
/// drawer_a task with Ψ from the true handle (pull 0.22 m, fingers across the bar), at the
/// default 240 Hz: as the trajectory times it (7.75 s), slowed to a 40 s episode (the paper's
/// robot episodes take 30-45 s), and padded to 40 s by standing still; plus building the world
/// and stepping it idle. `sim_s_per_s` is simulated seconds per wall-clock second.
/// Run: build/bench/bench_physics [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]

#include <filesystem>

#include <benchmark/benchmark.h>

#include "whirl/sim/physics.h"
#include "whirl/twin/stretch_ik.h"

namespace {

using namespace whirl;

struct Setup {
  twin::RobotModel robot =
      twin::RobotModel::LoadUrdf(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/stretch/stretch.urdf");
  twin::StretchIk ik{robot};
  sim::Task task =
      sim::LoadTaskYaml(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/tasks/drawer_a.yaml", robot);
  twin::Psi psi;

  Setup() {
    const Eigen::Vector3d h = sim::HandlePosition_B(task, 0.0);
    const Eigen::Vector3d axis = (sim::HandlePosition_B(task, 0.1) - h).normalized();
    const Eigen::Vector3d mid = h + 0.10 * axis, end = h + 0.22 * axis;
    psi.v = {h.x(), h.y(), h.z(), mid.x(), mid.y(), mid.z(), end.x(), end.y(), end.z(), 0.0, 0.0, M_PI / 2, 1.0};
  }
  // The trajectory with every joint speed scaled by `slow` (< 1 slows it down).
  twin::Trajectory Trajectory(double slow) const {
    twin::TrajectoryOptions options;
    for (auto& [name, v] : options.speeds) v *= slow;
    options.fallback_speed *= slow;
    options.base_speed_unstowed *= slow;
    options.gripper_s /= slow;
    return twin::MakeTrajectory(robot, ik, sim::StartPositions(task, robot), psi, options);
  }
};

const Setup& TheSetup() {
  static const Setup setup;
  return setup;
}

void Report(benchmark::State& state, const sim::EpisodeOutcome& o) {
  state.counters["sim_s"] = o.duration_s;
  state.counters["sim_s_per_s"] =
      benchmark::Counter(o.duration_s, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["success"] = o.success;
}

// The episode as the trajectory times it, then 0.5 s of settling.
void BM_DrawerEpisode(benchmark::State& state) {
  const Setup& s = TheSetup();
  const twin::Trajectory trajectory = s.Trajectory(1.0);
  sim::EpisodeOutcome o;
  for (auto _ : state) {
    o = sim::RunEpisode(s.task, s.robot, trajectory);
    benchmark::DoNotOptimize(o.object_displacement);
  }
  Report(state, o);
}
BENCHMARK(BM_DrawerEpisode)->Unit(benchmark::kMillisecond);

// The same motion slowed so that the episode lasts 40 s: the robot moves throughout.
void BM_DrawerEpisode40sMoving(benchmark::State& state) {
  const Setup& s = TheSetup();
  const double slow = s.Trajectory(1.0).duration_s() / 39.5;
  const twin::Trajectory trajectory = s.Trajectory(slow);
  sim::EpisodeOutcome o;
  for (auto _ : state) {
    o = sim::RunEpisode(s.task, s.robot, trajectory);
    benchmark::DoNotOptimize(o.object_displacement);
  }
  Report(state, o);
}
BENCHMARK(BM_DrawerEpisode40sMoving)->Unit(benchmark::kMillisecond);

// The trajectory at its own speed, then standing still until 40 s, with 10 Hz frames observed.
void BM_DrawerEpisode40sSettled(benchmark::State& state) {
  const Setup& s = TheSetup();
  const twin::Trajectory trajectory = s.Trajectory(1.0);
  const double settle_s = 40.0 - trajectory.duration_s();
  sim::EpisodeOutcome o;
  int frames = 0;
  for (auto _ : state) {
    o = sim::RunEpisode(s.task, s.robot, trajectory, {}, [&](const sim::EpisodeFrame&) { ++frames; }, 0.1,
                         settle_s);
    benchmark::DoNotOptimize(o.object_displacement);
  }
  Report(state, o);
}
BENCHMARK(BM_DrawerEpisode40sSettled)->Unit(benchmark::kMillisecond);

// Building the world: reading the kitchen's dynamics, the multibody, the robot's bodies.
void BM_BuildWorld(benchmark::State& state) {
  const Setup& s = TheSetup();
  for (auto _ : state) {
    sim::KitchenPhysics physics(s.task, s.robot);
    benchmark::DoNotOptimize(physics.time_s());
  }
}
BENCHMARK(BM_BuildWorld)->Unit(benchmark::kMicrosecond);

// One second (240 steps) of the kitchen at rest with the robot still at its start posture.
void BM_StepIdleOneSecond(benchmark::State& state) {
  const Setup& s = TheSetup();
  sim::KitchenPhysics physics(s.task, s.robot);
  const Eigen::VectorXd q = sim::StartPositions(s.task, s.robot);
  for (auto _ : state) {
    physics.Step(q, false, 1.0);
    benchmark::DoNotOptimize(physics.time_s());
  }
  state.counters["sim_s_per_s"] = benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_StepIdleOneSecond)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
