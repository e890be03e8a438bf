#include "whirl/learner/whirl.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <thread>
#include <tuple>

#include <gtest/gtest.h>

#include "source_dir.h"

#include "recording_robot.h"
#include "test_tmp.h"
#include "whirl/sim/kitchen_view.h"
#include "whirl/sim/simulated_robot.h"
#include "whirl/twin/config.h"

namespace whirl::learner {
namespace {

namespace fs = std::filesystem;
using whirl::testing::kSource;

// A task's robot side for the loop: the model, IK, the twin's screen on a scene (the simulated
// kitchen's, lifted through the exact calibration, or empty) and a RecordingRobot.
struct Bench {
  explicit Bench(const std::string& name, bool kitchen_scene)
      : task(sim::LoadTaskYaml(kSource / "assets/tasks" / (name + ".yaml"))),
        robot(twin::RobotModel::LoadUrdf(task.robot_urdf)),
        ik(robot),
        scene(kitchen_scene ? sim::SimScene(task, robot, task.X_BC, config.scene, 1)
                            : twin::Scene::FromPoints({}, {})),
        screen(robot, scene, config.screen),
        filter(screen) {}
  WhirlTask Task(const std::vector<cv::Mat>& human) {
    WhirlTask t;
    t.name = task.name;
    // The prior: the handle's grasp point, pulled 0.1 and 0.2 m towards the robot.
    const Eigen::Vector3d h = sim::HandlePosition_B(task, task.object_start);
    t.prior.v = {h.x(), h.y(), h.z(), h.x(), h.y() + 0.1, h.z(), h.x(), h.y() + 0.2, h.z(),
                 0.0, 0.0, M_PI / 2, 1.0};
    t.human_video = human;
    t.robot = &robot;
    t.ik = &ik;
    t.q_start = sim::StartPositions(task, robot);
    t.trajectory = config.trajectory;
    t.filter = &filter;
    t.robot_io = &recorder;
    t.camera = task.camera;
    t.X_BC = task.X_BC;
    return t;
  }
  twin::DryRunConfig config;
  sim::Task task;
  twin::RobotModel robot;
  twin::StretchIk ik;
  twin::Scene scene;
  twin::Screen screen;
  twin::SafetyFilter filter;
  testing::RecordingRobot recorder;
};

std::vector<cv::Mat> GreyVideo(int level) {
  std::vector<cv::Mat> v;
  for (int i = 0; i < 3; ++i) v.emplace_back(cv::Size(32, 24), CV_8UC3, cv::Scalar(level, level, level + 10 * i));
  return v;
}

WhirlConfig Quick() {
  WhirlConfig c;
  c.agent_agnostic = false;  // the recording robot's frames show no robot
  c.agent_agnostic_change = false;
  c.cvae.epochs = 30;
  c.augment.copies = 2;
  c.seed = 42;
  return c;
}

std::string WholeFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The safety check: >= 10,000 proposed samples, wide enough (σ = 4 scaled units: 20 cm,
// 1.2 rad) that many fail the screen; every trajectory the robot received passes an independent
// screen of the same scene, and the robot received exactly the samples recorded as executed.
TEST(WhirlSafety, NoSampleThatFailsTheScreenReachesTheRobot) {
  Bench drawer("drawer_a", /*kitchen_scene=*/true), door("door_a", true);
  const std::unique_ptr<VideoEncoder> encoder = MakeBuiltinEncoder();
  const fs::path dir = whirl::testing::UniqueTempPath("whirl_safety");
  fs::remove_all(dir);
  ExperimentStore store = ExperimentStore::Create(dir);
  WhirlConfig config = Quick();
  config.sigma = 4.0;
  config.samples = 1250;
  config.iterations = 4;
  config.max_attempts = 3;
  config.cvae.epochs = 10;
  Whirl whirl(config, *encoder, store);
  whirl.Train({drawer.Task(GreyVideo(100)), door.Task(GreyVideo(120))});

  int proposed = 0, rejected = 0, executed = 0;
  std::map<std::string, int> reasons;
  for (const SampleRecord& r : store.records()) {
    ++proposed;
    if (r.executed) {
      ++executed;
      EXPECT_EQ(r.verdict, "ok");
    } else {
      ++rejected;
      ++reasons[r.verdict];
      EXPECT_NE(r.verdict, "ok");
    }
  }
  std::printf("%d samples proposed, %d rejected by the screen, %d executed\n", proposed, rejected, executed);
  for (const auto& [reason, n] : reasons) std::printf("  %-16s %d\n", reason.c_str(), n);
  EXPECT_GE(proposed, 10000);
  EXPECT_GE(rejected, 1000);  // the screen was exercised
  EXPECT_EQ(static_cast<std::size_t>(executed), drawer.recorder.received().size() + door.recorder.received().size());
  // An independent screen (its own instance over the same scene) passes everything received.
  for (Bench* b : {&drawer, &door}) {
    const twin::Screen independent(b->robot, b->scene, b->config.screen);
    int failed = 0;
    for (const twin::Trajectory& t : b->recorder.received()) failed += !independent.Check(t).ok;
    EXPECT_EQ(failed, 0) << b->task.name;
  }
  fs::remove_all(dir);
}

// The "no agent-agnostic" ablation changes the cost alone (issue 20): with the simulated Stretch
// in the frames, its change scores are the full method's, sample for sample, while its costs are
// not; the old ablation, which also left the robot in the change score's frames, changed both.
TEST(WhirlAblation, NoAgentAgnosticChangesTheCostOnly) {
  Bench drawer("drawer_a", /*kitchen_scene=*/true);
  sim::SimulatedRobot simulated(drawer.task, drawer.robot);
  const std::unique_ptr<VideoEncoder> encoder = MakeBuiltinEncoder();
  std::vector<cv::Mat> human;
  for (int i = 0; i < 3; ++i) human.emplace_back(cv::Size(160, 120), CV_8UC3, cv::Scalar(90, 100, 110 + 20 * i));
  const auto run = [&](bool agent_agnostic, bool agent_agnostic_change, const char* name) {
    const fs::path dir = whirl::testing::UniqueTempPath(std::string("whirl_ablation_") + name);
    fs::remove_all(dir);
    ExperimentStore store = ExperimentStore::Create(dir);
    WhirlConfig config = Quick();
    config.agent_agnostic = agent_agnostic;
    config.agent_agnostic_change = agent_agnostic_change;
    config.iterations = 1;
    config.samples = 3;
    config.elites = 2;
    Whirl whirl(config, *encoder, store);
    WhirlTask t = drawer.Task(human);
    t.robot_io = &simulated;
    t.camera = simulated.camera();
    whirl.Train({t});
    std::vector<SampleRecord> executed;
    for (const SampleRecord& r : store.records()) {
      if (r.executed) executed.push_back(r);
    }
    fs::remove_all(dir);
    return executed;
  };
  const auto full = run(true, true, "full");
  const auto ablation = run(false, true, "ablation");
  const auto both = run(false, false, "both");
  ASSERT_GE(full.size(), 2u);
  ASSERT_EQ(full.size(), ablation.size());
  ASSERT_EQ(full.size(), both.size());
  int costs_differ = 0, old_changes_differ = 0;
  for (std::size_t i = 0; i < full.size(); ++i) {
    EXPECT_EQ(full[i].psi.v, ablation[i].psi.v) << i;  // the same draws and episodes
    EXPECT_EQ(full[i].change, ablation[i].change) << i;
    costs_differ += full[i].cost != ablation[i].cost;
    old_changes_differ += full[i].change != both[i].change;
  }
  EXPECT_EQ(costs_differ, static_cast<int>(full.size()));
  EXPECT_EQ(old_changes_differ, static_cast<int>(full.size()));  // the old ablation's change was another
}

// The start posture is where the robot says it is, not the task's (issue 18).
TEST(WhirlStart, TrajectoriesStartWhereTheRobotSaysItIs) {
  Bench drawer("drawer_a", /*kitchen_scene=*/false);
  Eigen::VectorXd reported = sim::StartPositions(drawer.task, drawer.robot);
  reported[drawer.robot.joints()[drawer.robot.JointIndex("joint_lift")].q_index] += 0.02;
  drawer.recorder.reported = reported;
  const std::unique_ptr<VideoEncoder> encoder = MakeBuiltinEncoder();
  const fs::path dir = whirl::testing::UniqueTempPath("whirl_start");
  fs::remove_all(dir);
  ExperimentStore store = ExperimentStore::Create(dir);
  WhirlConfig config = Quick();
  config.iterations = 1;
  config.samples = 4;
  config.elites = 2;
  Whirl(config, *encoder, store).Train({drawer.Task(GreyVideo(100))});
  ASSERT_FALSE(drawer.recorder.received().empty());
  for (const twin::Trajectory& t : drawer.recorder.received()) EXPECT_TRUE(t.steps.front().q == reported);
  fs::remove_all(dir);
}

// A start posture that fails the screen stops the run at once, saying so, with the sample recorded
// as not executed (robot_error); resumed from a good start, the record without that line is an
// uninterrupted run's.
TEST(WhirlStart, AStartThatFailsTheScreenStopsTheRunOnceSayingSo) {
  Bench drawer("drawer_a", /*kitchen_scene=*/false);
  const std::unique_ptr<VideoEncoder> encoder = MakeBuiltinEncoder();
  WhirlConfig config = Quick();
  config.iterations = 2;
  config.samples = 4;
  config.elites = 2;
  const fs::path a = whirl::testing::UniqueTempPath("whirl_start_ok"), b = whirl::testing::UniqueTempPath("whirl_start_bad");
  fs::remove_all(a);
  fs::remove_all(b);
  {
    ExperimentStore store = ExperimentStore::Create(a);
    Whirl(config, *encoder, store).Train({drawer.Task(GreyVideo(100))});
  }
  // The arm all the way down: the wrist's pitch link in the base (self_collision).
  drawer.recorder.reported = drawer.robot.ZeroPositions();
  const std::size_t received = drawer.recorder.received().size();
  {
    ExperimentStore store = ExperimentStore::Create(b);
    try {
      Whirl(config, *encoder, store).Train({drawer.Task(GreyVideo(100))});
      FAIL() << "a colliding start posture was not refused";
    } catch (const twin::StartPostureRejected& e) {
      EXPECT_NE(std::string(e.what()).find("the start posture fails the screen: self_collision"), std::string::npos)
          << e.what();
    }
    ASSERT_EQ(store.records().size(), 1u);
    EXPECT_FALSE(store.records()[0].executed);
    EXPECT_NE(store.records()[0].robot_error.find("start posture"), std::string::npos);
    EXPECT_EQ(drawer.recorder.received().size(), received) << "the robot was sent a sample from a refused start";
  }
  drawer.recorder.reported.reset();
  {
    ExperimentStore store = ExperimentStore::Resume(b);
    Whirl(config, *encoder, store).Train({drawer.Task(GreyVideo(100))});
  }
  const std::string full = WholeFile(b / "record.jsonl");
  const std::string without_first = full.substr(full.find('\n') + 1);
  EXPECT_EQ(without_first, WholeFile(a / "record.jsonl"));
  fs::remove_all(a);
  fs::remove_all(b);
}

// Test instances (evaluate_only) are sampled and executed every iteration, from π only (never
// π_exp: here every training sample of iteration >= 1 explores), and never fitted to: the
// training task's record and the fitted policies are those of a run without the test task.
TEST(WhirlBaselines, TestInstancesAreEvaluatedAndNeverFittedTo) {
  Bench drawer("drawer_a", /*kitchen_scene=*/false), door("door_a", false);
  const std::unique_ptr<VideoEncoder> encoder = MakeBuiltinEncoder();
  WhirlConfig config = Quick();
  config.iterations = 3;
  config.samples = 6;
  config.elites = 3;
  config.test_samples = 4;
  config.explore_probability = 1.0;
  const fs::path a = whirl::testing::UniqueTempPath("whirl_eval_a"), b = whirl::testing::UniqueTempPath("whirl_eval_b");
  fs::remove_all(a);
  fs::remove_all(b);
  ExperimentStore store_a = ExperimentStore::Create(a), store_b = ExperimentStore::Create(b);
  Whirl(config, *encoder, store_a).Train({drawer.Task(GreyVideo(100))});
  WhirlTask test = door.Task(GreyVideo(160));
  test.evaluate_only = true;
  Whirl(config, *encoder, store_b).Train({drawer.Task(GreyVideo(100)), test});

  std::vector<std::string> train_a, train_b;
  std::map<int, int> test_per_iteration;
  for (const SampleRecord& r : store_a.records()) train_a.push_back(SampleRecordJson(r));
  for (const SampleRecord& r : store_b.records()) {
    if (r.task == "drawer_a") {
      train_b.push_back(SampleRecordJson(r));
      if (r.iteration > 0) {
        EXPECT_EQ(r.policy, "pi_exp");
      }
    } else {
      EXPECT_EQ(r.task, "door_a");
      EXPECT_EQ(r.policy, r.iteration == 0 ? "gaussian" : "pi") << "iteration " << r.iteration;
      if (r.attempt == 0) ++test_per_iteration[r.iteration];
    }
  }
  EXPECT_EQ(train_a, train_b);
  EXPECT_EQ(test_per_iteration, (std::map<int, int>{{0, 4}, {1, 4}, {2, 4}}));
  for (int it = 0; it < 3; ++it) {
    const std::string name = "checkpoints/iter_00" + std::to_string(it) + "/pi.bin";
    EXPECT_EQ(WholeFile(a / name), WholeFile(b / name)) << name;
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

// Behaviour cloning: one L2 fit to iteration 0's elites; every later sample is its prediction
// (the same ΔΨ for the task), and no CVAE is fitted.
TEST(WhirlBaselines, BehaviourCloningFitsOnceAndExecutesItsPrediction) {
  Bench drawer("drawer_a", /*kitchen_scene=*/false);
  const std::unique_ptr<VideoEncoder> encoder = MakeBuiltinEncoder();
  WhirlConfig config = Quick();
  config.iterations = 3;
  config.samples = 6;
  config.elites = 3;
  config.behaviour_cloning = true;
  const fs::path dir = whirl::testing::UniqueTempPath("whirl_bc");
  fs::remove_all(dir);
  ExperimentStore store = ExperimentStore::Create(dir);
  Whirl whirl(config, *encoder, store);
  whirl.Train({drawer.Task(GreyVideo(100))});
  ASSERT_NE(whirl.bc_policy(), nullptr);
  EXPECT_EQ(whirl.policy(), nullptr);
  std::optional<std::array<double, 13>> first;
  int bc = 0;
  for (const SampleRecord& r : store.records()) {
    if (r.iteration == 0) {
      EXPECT_EQ(r.policy, "gaussian");
      continue;
    }
    EXPECT_EQ(r.policy, "bc");
    ++bc;
    if (!first) first = r.delta_psi;
    EXPECT_EQ(r.delta_psi, *first);
  }
  EXPECT_GE(bc, 12);
  for (int it = 0; it < 3; ++it) {
    const fs::path c = dir / ("checkpoints/iter_00" + std::to_string(it));
    EXPECT_TRUE(fs::exists(c / "bc.bin")) << c;
    EXPECT_FALSE(fs::exists(c / "pi.bin")) << c;
  }
  fs::remove_all(dir);
}

// Runs one training in a child process (torch is never initialised in the test's own process,
// so that fork is safe): Create or Resume `dir`, Train. Returns the child's pid.
pid_t TrainInChild(const fs::path& dir) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  int code = 0;
  try {
    Bench drawer("drawer_a", /*kitchen_scene=*/false);
    const std::unique_ptr<VideoEncoder> encoder = MakeBuiltinEncoder();
    ExperimentStore store = fs::exists(dir / "record.jsonl") ? ExperimentStore::Resume(dir)
                                                              : ExperimentStore::Create(dir);
    const WhirlConfig config = Quick();
    Whirl whirl(config, *encoder, store);
    whirl.Train({drawer.Task(GreyVideo(100))});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "child: %s\n", e.what());
    code = 3;
  }
  std::fflush(nullptr);
  ::_exit(code);
}

int Wait(pid_t pid, bool* killed) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  *killed = WIFSIGNALED(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The resume check: training killed (SIGKILL) at random moments, >= 20 times, and resumed
// each time, ends with a record byte-identical to an uninterrupted run's with the same seed, and
// the same final policy.
TEST(WhirlResume, KilledAtRandomAndResumedEqualsAnUninterruptedRun) {
  const fs::path reference = whirl::testing::UniqueTempPath("whirl_reference");
  const fs::path resumed = whirl::testing::UniqueTempPath("whirl_resumed");
  fs::remove_all(reference);
  fs::remove_all(resumed);
  const auto start = std::chrono::steady_clock::now();
  bool killed = false;
  ASSERT_EQ(Wait(TrainInChild(reference), &killed), 0);
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const std::string want = WholeFile(reference / "record.jsonl");
  ASSERT_FALSE(want.empty());
  std::mt19937 rng(7);
  int kills = 0, runs = 0, trials = 0;
  std::vector<std::size_t> lines_at_kill;
  // Trials until 20 kills: each trial trains from scratch in `resumed`, killed at a random
  // moment of each run and resumed until a run completes; then its record and policies must
  // equal the uninterrupted run's.
  while (kills < 20) {
    ++trials;
    fs::remove_all(resumed);
    while (true) {
      ++runs;
      ASSERT_LT(runs, 400) << "no progress";
      const pid_t pid = TrainInChild(resumed);
      // Somewhere in a run's time: the setup, a sample, a fit or a checkpoint.
      std::this_thread::sleep_for(std::chrono::duration<double>(
          std::uniform_real_distribution<double>(0.02, 1.0)(rng) * run_s));
      ::kill(pid, SIGKILL);
      const int code = Wait(pid, &killed);
      if (killed) {
        ++kills;
        const std::string text = WholeFile(resumed / "record.jsonl");
        lines_at_kill.push_back(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')));
        continue;
      }
      ASSERT_EQ(code, 0) << "a resumed run failed";
      break;
    }
    SCOPED_TRACE("trial " + std::to_string(trials));
    EXPECT_EQ(WholeFile(resumed / "record.jsonl"), want);
    for (int it = 0; it < 3; ++it) {
      char name[32];
      std::snprintf(name, sizeof(name), "checkpoints/iter_%03d/pi.bin", it);
      EXPECT_EQ(WholeFile(resumed / name), WholeFile(reference / name)) << name;
      std::snprintf(name, sizeof(name), "checkpoints/iter_%03d/pi_exp.bin", it);
      EXPECT_EQ(WholeFile(resumed / name), WholeFile(reference / name)) << name;
    }
  }
  std::printf("uninterrupted run %.2f s; %d kills over %d runs in %d trials; record lines at each kill:",
              run_s, kills, runs, trials);
  for (std::size_t n : lines_at_kill) std::printf(" %zu", n);
  std::printf("\n");
  EXPECT_GE(kills, 20);
  fs::remove_all(reference);
  fs::remove_all(resumed);
}

// A store written with another seed is refused on resume, naming the line.
TEST(WhirlResume, ARecordOfAnotherSeedIsRefused) {
  const fs::path dir = whirl::testing::UniqueTempPath("whirl_other_seed");
  fs::remove_all(dir);
  {
    ExperimentStore store = ExperimentStore::Create(dir);
    SampleRecord r;
    r.task = "drawer_a";
    r.policy = "gaussian";
    r.delta_psi[0] = 0.5;
    store.Append(r);
  }
  const pid_t pid = ::fork();
  if (pid == 0) {
    int code = 0;
    try {
      Bench drawer("drawer_a", false);
      const std::unique_ptr<VideoEncoder> encoder = MakeBuiltinEncoder();
      ExperimentStore store = ExperimentStore::Resume(dir);
      const WhirlConfig config = Quick();
      Whirl whirl(config, *encoder, store);
      whirl.Train({drawer.Task(GreyVideo(100))});
    } catch (const std::runtime_error& e) {
      code = std::string(e.what()).find("record.jsonl:1") != std::string::npos ? 7 : 8;
    } catch (...) {
      code = 9;
    }
    ::_exit(code);
  }
  bool killed = false;
  EXPECT_EQ(Wait(pid, &killed), 7);
  fs::remove_all(dir);
}


// A recording robot that is lost (RobotUnavailable) during its `lose_at`-th episode and then does
// not answer `silent` probes.
class LosingRobot : public testing::RecordingRobot {
 public:
  LosingRobot(int lose_at, int silent) : lose_at_(lose_at), silent_(silent) {}
  twin::RobotVideo Execute(const twin::ScreenedTrajectory& screened, std::uint64_t episode_seed) override {
    if (++episodes_ == lose_at_) throw twin::RobotUnavailable("link lost mid-episode");
    return RecordingRobot::Execute(screened, episode_seed);
  }
  std::optional<Eigen::VectorXd> ReportedPositions() override {
    if (episodes_ >= lose_at_ && silent_ > 0) {
      --silent_;
      throw twin::RobotUnavailable("not answering");
    }
    return RecordingRobot::ReportedPositions();
  }

 private:
  int lose_at_, silent_, episodes_ = 0;
};

// The record's lines without the robot_error ones, sorted by (iteration, task, sample, attempt).
std::vector<std::string> SortedRecord(const fs::path& file, int* lost) {
  std::ifstream in(file);
  std::vector<std::pair<std::tuple<int, std::string, int, int>, std::string>> rows;
  *lost = 0;
  for (std::string line; std::getline(in, line);) {
    const SampleRecord r = ParseSampleRecord(line, file.string());
    if (!r.robot_error.empty()) {
      ++*lost;
      continue;
    }
    rows.push_back({{r.iteration, r.task, r.index, r.attempt}, line});
  }
  std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (auto& row : rows) out.push_back(std::move(row.second));
  return out;
}

// Three robots at once — two in the drawer's kitchen, one of them lost mid-run — record what one
// robot per task records one sample after another, and fit the same policies.
TEST(WhirlPool, RobotsAtOnceRecordWhatOneAfterAnotherDoesAfterSorting) {
  Bench drawer("drawer_a", false), door("door_a", false);
  const std::unique_ptr<VideoEncoder> encoder = MakeBuiltinEncoder();
  WhirlConfig config = Quick();
  config.iterations = 2;
  config.samples = 8;
  config.elites = 3;
  const fs::path one = whirl::testing::UniqueTempPath("whirl_pool_one");
  const fs::path many = whirl::testing::UniqueTempPath("whirl_pool_many");
  fs::remove_all(one);
  fs::remove_all(many);
  {
    ExperimentStore store = ExperimentStore::Create(one);
    Whirl whirl(config, *encoder, store);
    whirl.Train({drawer.Task(GreyVideo(100)), door.Task(GreyVideo(140))});
  }
  LosingRobot drawer_1(/*lose_at=*/3, /*silent=*/2);
  testing::RecordingRobot drawer_2, door_1;
  RobotPoolOptions o;
  o.probe_period_s = 0.01;
  RobotPool pool({{"drawer-1", &drawer_1, nullptr, {"drawer_a"}},
                  {"drawer-2", &drawer_2, nullptr, {"drawer_a"}},
                  {"door-1", &door_1, nullptr, {"door_a"}}},
                 o);
  {
    ExperimentStore store = ExperimentStore::Create(many);
    Whirl whirl(config, *encoder, store);
    whirl.Train({drawer.Task(GreyVideo(100)), door.Task(GreyVideo(140))}, {}, &pool);
  }
  int lost_one = 0, lost_many = 0;
  const std::vector<std::string> want = SortedRecord(one / "record.jsonl", &lost_one);
  EXPECT_EQ(SortedRecord(many / "record.jsonl", &lost_many), want);
  EXPECT_EQ(lost_many, 1);
  EXPECT_GT(drawer_2.received().size(), 0u);
  EXPECT_GT(drawer_1.received().size(), 0u) << "the lost robot never came back";
  // Every sample the screen passed reached exactly one robot, once.
  EXPECT_EQ(drawer_1.received().size() + drawer_2.received().size() + door_1.received().size(),
            static_cast<std::size_t>(std::count_if(want.begin(), want.end(), [](const std::string& l) {
              return ParseSampleRecord(l, "record").verdict == "ok";
            })));
  for (const char* name : {"checkpoints/iter_000/pi.bin", "checkpoints/iter_001/pi.bin",
                           "checkpoints/iter_001/pi_exp.bin"}) {
    EXPECT_EQ(WholeFile(many / name), WholeFile(one / name)) << name;
  }
  fs::remove_all(one);
  fs::remove_all(many);
}

}  // namespace
}  // namespace whirl::learner
