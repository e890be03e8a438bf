#include "whirl/learner/whirl.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <random>
#include <stdexcept>
#include <tuple>

#include <opencv2/imgproc.hpp>

#include "whirl/common/split_mix.h"

namespace whirl::learner {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Bitwise equality of doubles (NaN == NaN), for checking a replayed record.
bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

}  // namespace

// A sample that executed: its residual and what it scored.
struct Whirl::Executed {
  Eigen::VectorXf delta;
  double cost = 0.0;
  double change = 0.0;
  int index = 0;
};

std::uint64_t DeriveSeed(std::uint64_t base, std::initializer_list<std::uint64_t> key) {
  std::uint64_t h = SplitMix(base);
  for (std::uint64_t k : key) h = SplitMix(h ^ SplitMix(k + 0x632BE59BD9B4E019ull));
  return h;
}

namespace {
// The indices of `n` frames of `size` evenly spaced from the first to the last (the nearest), or
// all of them when there are no more than n.
std::vector<int> EvenlySpacedIndices(int size, int n) {
  std::vector<int> out;
  if (n < 1 || size <= n) {
    for (int i = 0; i < size; ++i) out.push_back(i);
    return out;
  }
  for (int k = 0; k < n; ++k) {
    out.push_back(n == 1 ? size - 1 : static_cast<int>(std::lround(k * (size - 1.0) / (n - 1.0))));
  }
  return out;
}
}  // namespace

std::vector<cv::Mat> EvenlySpacedFrames(const std::vector<cv::Mat>& frames, int n) {
  std::vector<cv::Mat> out;
  for (int i : EvenlySpacedIndices(static_cast<int>(frames.size()), n)) out.push_back(frames[i]);
  return out;
}

bool WhirlConfig::IsValid(std::string* why) const {
  auto fail = [why](const std::string& s) {
    if (why != nullptr) *why = s;
    return false;
  };
  if (iterations < 1) return fail("iterations must be >= 1");
  if (samples < 1) return fail("samples must be >= 1");
  if (elites < 1 || elites > samples) return fail("elites must be in 1 .. samples");
  if (!(explore_probability >= 0.0 && explore_probability <= 1.0)) {
    return fail("explore_probability must be in [0, 1]");
  }
  if (!(sigma > 0.0)) return fail("sigma must be > 0");
  for (int i = 0; i < twin::kPsiSize; ++i) {
    if (!(psi_scale[i] > 0.0)) return fail("psi_scale[" + std::to_string(i) + "] must be > 0");
  }
  if (max_attempts < 1) return fail("max_attempts must be >= 1");
  if (robot_mask_dilate_px < 0) return fail("robot_mask_dilate_px must be >= 0");
  if (video_frames < 2) return fail("video_frames must be >= 2");
  if (test_samples < 1) return fail("test_samples must be >= 1");
  std::string sub;
  if (!cvae.IsValid(&sub)) return fail("cvae: " + sub);
  if (!augment.IsValid(&sub)) return fail("augment: " + sub);
  if (!encoder.IsValid(&sub)) return fail("encoder: " + sub);
  return true;
}

std::vector<cv::Mat> MakeHumanVideo(const std::vector<cv::Mat>& frames,
                                    const std::vector<prior::DetectionFrame>& detections,
                                    cv::Size size, bool agent_agnostic,
                                    const std::vector<cv::Mat>& person_masks) {
  std::vector<cv::Mat> out;
  out.reserve(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    cv::Mat small;
    cv::resize(frames[i], small, size, 0, 0, cv::INTER_AREA);
    if (agent_agnostic && i < detections.size()) {
      prior::DetectionFrame scaled = detections[i];
      const double sx = static_cast<double>(size.width) / frames[i].cols;
      const double sy = static_cast<double>(size.height) / frames[i].rows;
      for (prior::HandDetection& h : scaled.hands) {
        h.bbox_px = {h.bbox_px[0] * sx, h.bbox_px[1] * sy, h.bbox_px[2] * sx, h.bbox_px[3] * sy};
      }
      cv::Mat mask = HumanMask(scaled, size);
      if (i < person_masks.size() && !person_masks[i].empty()) {
        mask |= PersonMask(person_masks[i], size);
      }
      if (cv::countNonZero(mask) > 0) small = Inpaint(small, mask, size.width);
    }
    out.push_back(std::move(small));
  }
  return out;
}

std::vector<cv::Mat> AgentAgnosticRobotVideo(const twin::RobotVideo& video, const WhirlTask& task,
                                             int dilate_px, bool agent_agnostic) {
  if (!agent_agnostic) return video.colour;
  std::vector<cv::Mat> out;
  out.reserve(video.colour.size());
  for (std::size_t i = 0; i < video.colour.size(); ++i) {
    const cv::Mat mask = RobotMask(*task.robot, video.q_robot.at(i), task.camera, task.X_BC, dilate_px);
    out.push_back(cv::countNonZero(mask) > 0 ? Inpaint(video.colour[i], mask, video.colour[i].cols)
                                             : video.colour[i]);
  }
  return out;
}

Whirl::Whirl(const WhirlConfig& config, const VideoEncoder& encoder, ExperimentStore& store)
    : config_(config), encoder_(encoder), store_(store) {}

Eigen::VectorXf Whirl::Condition(const std::vector<cv::Mat>& human_video) const {
  return encoder_.EncodeVideo(human_video);
}

namespace {

// `pooled`: a pool executes the samples, so that a task needs no robot_io of its own.
void CheckTasks(const WhirlConfig& config, const std::vector<WhirlTask>& tasks, bool pooled) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument("WHIRL config: " + why);
  if (tasks.empty()) throw std::invalid_argument("WHIRL: no tasks");
  for (const WhirlTask& t : tasks) {
    const std::string where = "WHIRL task '" + t.name + "': ";
    if (!t.robot || !t.ik || !t.filter || (!t.robot_io && !pooled)) {
      throw std::invalid_argument(where + "robot, ik, filter and robot_io must be set");
    }
    if (t.human_video.empty()) throw std::invalid_argument(where + "no human video");
    if (t.q_start.size() != t.robot->num_positions()) {
      throw std::invalid_argument(where + "q_start has " + std::to_string(t.q_start.size()) +
                                  " positions, the robot " + std::to_string(t.robot->num_positions()));
    }
  }
  if (std::none_of(tasks.begin(), tasks.end(), [](const WhirlTask& t) { return !t.evaluate_only; })) {
    throw std::invalid_argument("WHIRL: every task is evaluate_only: nothing to train on");
  }
}

// A sample's residual ΔΨ (scaled units) and the policy that drew it.
struct Draw {
  Eigen::VectorXf delta;
  std::string policy;
};

// Iteration 0 (and any iteration before a policy exists): N(0, σ²); behaviour cloning: its
// prediction; later: π_exp with probability p (training tasks), π otherwise.
Draw DrawResidual(const WhirlConfig& config, int it, bool evaluate_only,
                  const Eigen::VectorXf& condition, std::uint64_t seed,
                  const RegressionPolicy* bc, const CvaePolicy* pi, const CvaePolicy* pi_exp) {
  Draw d{Eigen::VectorXf(twin::kPsiSize), ""};
  std::mt19937_64 rng(seed);
  const bool explore =
      std::uniform_real_distribution<double>(0.0, 1.0)(rng) < config.explore_probability;
  if (bc != nullptr) {
    d.delta = bc->Predict(condition);
    d.policy = "bc";
  } else if (it == 0 || pi == nullptr) {
    std::normal_distribution<double> normal(0.0, config.sigma);
    for (int i = 0; i < twin::kPsiSize; ++i) d.delta[i] = static_cast<float>(normal(rng));
    d.policy = "gaussian";
  } else if (explore && pi_exp != nullptr && !evaluate_only) {
    d.delta = pi_exp->Sample(condition, DeriveSeed(seed, {1}));
    d.policy = "pi_exp";
  } else {
    d.delta = pi->Sample(condition, DeriveSeed(seed, {1}));
    d.policy = "pi";
  }
  return d;
}

// The record of a draw before it is screened: Ψ = prior + ΔΨ · psi_scale.
SampleRecord NewRecord(int it, const WhirlTask& task, int m, int attempt, const Draw& draw,
                       const twin::PsiArray& psi_scale) {
  SampleRecord r;
  r.iteration = it;
  r.task = task.name;
  r.index = m;
  r.attempt = attempt;
  r.policy = draw.policy;
  for (int i = 0; i < twin::kPsiSize; ++i) r.delta_psi[i] = draw.delta[i];
  r.psi = task.prior.PlusScaled(r.delta_psi, psi_scale);
  return r;
}

// Replaying an interrupted run: the record (line `line` of `file`) must be what this run draws.
void CheckReplay(const SampleRecord& old, const SampleRecord& r, std::size_t line,
                 const std::filesystem::path& file) {
  bool same = old.iteration == r.iteration && old.task == r.task && old.index == r.index &&
              old.attempt == r.attempt && old.policy == r.policy;
  for (int i = 0; i < twin::kPsiSize && same; ++i) same = SameBits(old.delta_psi[i], r.delta_psi[i]);
  if (same) return;
  throw std::runtime_error(
      file.string() + ":" + std::to_string(line) + ": the recorded sample (iteration " +
      std::to_string(old.iteration) + ", task " + old.task + ", sample " +
      std::to_string(old.index) + ", attempt " + std::to_string(old.attempt) + ", " +
      old.policy + ") is not what this config draws there (iteration " +
      std::to_string(r.iteration) + ", task " + r.task + ", sample " + std::to_string(r.index) +
      ", attempt " + std::to_string(r.attempt) + ", " + r.policy +
      "): resume with the config and tasks the experiment was started with");
}

// The video cut to `n` frames (and the joint readings with them) before masking.
twin::RobotVideo CutVideo(const twin::RobotVideo& video, int n) {
  twin::RobotVideo cut;
  for (int i : EvenlySpacedIndices(static_cast<int>(video.colour.size()), n)) {
    cut.colour.push_back(video.colour[i]);
    cut.q_robot.push_back(video.q_robot.at(i));
  }
  cut.stopped = video.stopped;
  cut.stop_reason = video.stop_reason;
  return cut;
}

}  // namespace

// One Train call's state. `mutex` guards the store, `recorded`, the policies' draws, the screen
// and the progress: RunSample runs on several threads with a pool.
struct Whirl::Run {
  const std::vector<WhirlTask>& tasks;
  // Per task: Φ of V's augmented copies, c = Φ(V), and the augmentations' seed.
  std::vector<std::vector<Eigen::VectorXf>> human;
  std::vector<Eigen::VectorXf> condition;
  std::vector<std::uint64_t> augment_seed;
  // (iteration, task, sample, attempt) → its line in the store (from 1), for every record but
  // those the robot was lost on: what a resumed run, or a sample dealt again, replays.
  std::map<std::tuple<int, std::string, int, int>, std::size_t> recorded;
  const WhirlProgress& progress;
  std::mutex mutex;
};

void Whirl::ScreenAndExecute(Run& run, int k, twin::Robot& robot, const twin::SuccessJudge* judge,
                             std::uint64_t seed, SampleRecord& r) const {
  const WhirlTask& task = run.tasks[k];
  // The start is where the robot says it is (a robot that does not report: the task's). A person
  // at the robot may skip the sample before it is drawn into a trajectory.
  Eigen::VectorXd q_start;
  try {
    q_start = robot.ReportedPositions().value_or(task.q_start);
  } catch (const twin::SampleSkipped& e) {
    r.verdict = "skipped";
    r.cost = kNaN;
    r.change = kNaN;
    r.stop_reason = e.what();
    return;
  }
  std::optional<twin::ScreenedTrajectory> screened;
  {
    std::lock_guard<std::mutex> lock(run.mutex);  // the screen keeps scratch space
    if (const twin::Verdict start = task.filter->CheckStart(q_start); !start.ok) {
      throw twin::StartPostureRejected("task '" + task.name + "': " + twin::StartPostureMessage(start));
    }
    const twin::Trajectory trajectory = twin::MakeTrajectory(*task.robot, *task.ik, q_start, r.psi, task.trajectory);
    twin::Verdict verdict;
    screened = task.filter->Check(trajectory, &verdict);
    r.verdict = verdict.ok ? "ok" : verdict.reason;
    r.verdict_step = verdict.step;
    r.verdict_link = verdict.link;
    r.verdict_detail = verdict.detail;
  }
  r.cost = kNaN;
  r.change = kNaN;
  if (!screened) return;
  twin::RobotVideo executed;
  try {
    executed = robot.Execute(*screened, DeriveSeed(seed, {2}));
  } catch (const twin::SampleSkipped& e) {  // a person chose not to run it: replaced like a rejection
    r.stop_reason = e.what();
    return;
  }
  if (executed.colour.empty()) {  // the robot refused the trajectory: a failed episode, its reason kept
    r.stopped = true;
    r.stop_reason = executed.stop_reason;
    return;
  }
  const twin::RobotVideo video = CutVideo(executed, config_.video_frames);
  // The cost's frames follow `agent_agnostic` (the ablation); the change score's are agent-agnostic
  // in every variant, so that the ablation changes the cost alone.
  const std::vector<cv::Mat> frames =
      AgentAgnosticRobotVideo(video, task, config_.robot_mask_dilate_px, config_.agent_agnostic);
  const std::vector<cv::Mat> change_frames =
      config_.agent_agnostic_change == config_.agent_agnostic
          ? frames
          : AgentAgnosticRobotVideo(video, task, config_.robot_mask_dilate_px, config_.agent_agnostic_change);
  r.executed = true;
  // The same augmentations for every sample of the task (augment_seed): the elites are chosen by
  // comparing the samples' costs, so each must be measured through the same views. (Seeded per
  // sample, the crops and flips moved the cost more than a drawer's opening did:
  // docs/learner.md, "The cost's augmentations".)
  r.cost = EncodedVideoCost(encoder_, run.human[k], frames, config_.augment, run.augment_seed[k]);
  r.change = ChangeScore(encoder_, change_frames);
  r.stopped = video.stopped;
  r.stop_reason = video.stop_reason;
  if (judge != nullptr) r.success = judge->LastSuccess();
}

int Whirl::SamplesOf(const WhirlTask& task) const {
  return task.evaluate_only ? config_.test_samples : config_.samples;
}

std::optional<Whirl::Executed> Whirl::RunSample(Run& run, int it, int k, int m, twin::Robot& robot,
                                                const twin::SuccessJudge* judge) const {
  const WhirlTask& task = run.tasks[k];
  std::optional<Executed> out;
  for (int attempt = 0; attempt < config_.max_attempts && !out; ++attempt) {
    const std::uint64_t seed = DeriveSeed(config_.seed, {static_cast<std::uint64_t>(it), static_cast<std::uint64_t>(k),
                                                         static_cast<std::uint64_t>(m), static_cast<std::uint64_t>(attempt)});
    std::unique_lock<std::mutex> lock(run.mutex);
    const Draw draw = DrawResidual(config_, it, task.evaluate_only, run.condition[k], seed, bc_.get(), pi_.get(), pi_exp_.get());
    SampleRecord r = NewRecord(it, task, m, attempt, draw, config_.psi_scale);
    const auto found = run.recorded.find({it, task.name, m, attempt});
    if (found != run.recorded.end()) {
      CheckReplay(store_.records()[found->second - 1], r, found->second, store_.dir() / "record.jsonl");
      r = store_.records()[found->second - 1];
    } else {
      lock.unlock();
      try {
        ScreenAndExecute(run, k, robot, judge, seed, r);
      } catch (const twin::RobotUnavailable& e) {
        // Recorded as not executed; a resumed run, or the robot that gets the sample next, runs it again.
        r.executed = false;
        r.robot_error = e.what();
        lock.lock();
        store_.Append(r);
        throw;
      }
      lock.lock();
      store_.Append(r);
      run.recorded[{it, task.name, m, attempt}] = store_.records().size();
    }
    if (r.executed) out = Executed{draw.delta, r.cost, r.change, m};
  }
  std::lock_guard<std::mutex> lock(run.mutex);
  if (run.progress) run.progress(it, task.name, m + 1, SamplesOf(task));
  return out;
}

std::vector<std::vector<Whirl::Executed>> Whirl::RunIteration(Run& run, int it, RobotPool* pool) const {
  const std::size_t K = run.tasks.size();
  std::vector<int> jobs(K);
  std::vector<std::vector<std::optional<Executed>>> slots(K);
  std::vector<std::string> names(K);
  for (std::size_t k = 0; k < K; ++k) {
    jobs[k] = SamplesOf(run.tasks[k]);
    slots[k].resize(jobs[k]);
    names[k] = run.tasks[k].name;
  }
  if (pool == nullptr) {
    for (std::size_t k = 0; k < K; ++k) {
      for (int m = 0; m < jobs[k]; ++m) {
        slots[k][m] = RunSample(run, it, static_cast<int>(k), m, *run.tasks[k].robot_io, run.tasks[k].judge);
      }
    }
  } else {
    pool->Deal(names, jobs, [&](int k, int m, const PooledRobot& robot) {
      slots[k][m] = RunSample(run, it, k, m, *robot.robot, robot.judge);  // each slot is one job's
    });
  }
  // Only the training tasks' samples are fitted to, in sample order whatever order they ran in.
  std::vector<std::vector<Executed>> executed(K);
  for (std::size_t k = 0; k < K; ++k) {
    if (run.tasks[k].evaluate_only) continue;
    for (const std::optional<Executed>& e : slots[k]) {
      if (e) executed[k].push_back(*e);
    }
  }
  return executed;
}

void Whirl::Train(const std::vector<WhirlTask>& tasks, const WhirlProgress& progress, RobotPool* pool) {
  CheckTasks(config_, tasks, pool != nullptr);
  const int K = static_cast<int>(tasks.size());
  Run run{tasks, std::vector<std::vector<Eigen::VectorXf>>(K), std::vector<Eigen::VectorXf>(K),
          std::vector<std::uint64_t>(K), {}, progress, {}};
  for (int k = 0; k < K; ++k) {
    const std::vector<cv::Mat> video = EvenlySpacedFrames(tasks[k].human_video, config_.video_frames);
    run.augment_seed[k] = DeriveSeed(config_.seed, {4, static_cast<std::uint64_t>(k)});
    run.condition[k] = Condition(video);
    run.human[k] = EncodeCopies(encoder_, video, config_.augment, run.augment_seed[k]);
  }
  // A sample the robot was lost on stands for nothing: it is executed again.
  const std::vector<SampleRecord>& recorded = store_.records();
  for (std::size_t i = 0; i < recorded.size(); ++i) {
    const SampleRecord& r = recorded[i];
    if (r.robot_error.empty()) run.recorded[{r.iteration, r.task, r.index, r.attempt}] = i + 1;
  }
  for (int it = 0; it < config_.iterations; ++it) {
    const std::vector<std::vector<Executed>> executed = RunIteration(run, it, pool);
    if (!LoadCheckpoint(it)) FitIteration(it, executed, run.condition);
  }
}

bool Whirl::LoadCheckpoint(int it) {
  if (!store_.HasCheckpoint(it)) return false;
  const auto dir = store_.CheckpointDir(it);
  if (std::filesystem::exists(dir / "pi.bin")) {
    pi_ = std::make_unique<CvaePolicy>(CvaePolicy::Load(dir / "pi.bin"));
    pi_exp_ = std::make_unique<CvaePolicy>(CvaePolicy::Load(dir / "pi_exp.bin"));
  }
  if (std::filesystem::exists(dir / "bc.bin")) {
    bc_ = std::make_unique<RegressionPolicy>(RegressionPolicy::Load(dir / "bc.bin"));
  }
  return true;
}

void Whirl::FitIteration(int it, const std::vector<std::vector<Executed>>& executed,
                         const std::vector<Eigen::VectorXf>& condition) {
  if (config_.behaviour_cloning && bc_) {
    // Behaviour cloning fits once, after iteration 0.
    store_.WriteCheckpoint(it, [&](const std::filesystem::path& tmp) { bc_->Save(tmp / "bc.bin"); });
    return;
  }
  // π to each task's elites (lowest cost), π_exp to the samples that changed the scene most.
  std::vector<Eigen::VectorXf> c_task, x_task, c_exp, x_exp;
  for (std::size_t k = 0; k < executed.size(); ++k) {
    std::vector<Executed> by_cost = executed[k], by_change = executed[k];
    std::stable_sort(by_cost.begin(), by_cost.end(),
                     [](const Executed& a, const Executed& b) { return a.cost < b.cost; });
    std::stable_sort(by_change.begin(), by_change.end(),
                     [](const Executed& a, const Executed& b) { return a.change > b.change; });
    const std::size_t n = std::min<std::size_t>(config_.elites, by_cost.size());
    for (std::size_t i = 0; i < n; ++i) {
      c_task.push_back(condition[k]);
      x_task.push_back(by_cost[i].delta);
      c_exp.push_back(condition[k]);
      x_exp.push_back(by_change[i].delta);
    }
  }
  if (!x_task.empty()) {
    auto rows = [&](const std::vector<Eigen::VectorXf>& v) {
      Eigen::MatrixXf m(static_cast<Eigen::Index>(v.size()), v[0].size());
      for (std::size_t i = 0; i < v.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
      return m;
    };
    const int condition_dim = static_cast<int>(condition[0].size());
    const auto it_seed = static_cast<std::uint64_t>(it);
    if (config_.behaviour_cloning) {
      bc_ = std::make_unique<RegressionPolicy>(condition_dim, twin::kPsiSize, config_.cvae,
                                               DeriveSeed(config_.seed, {1000, 2}));
      bc_->Fit(rows(c_task), rows(x_task), DeriveSeed(config_.seed, {1003, it_seed}));
      store_.WriteCheckpoint(it, [&](const std::filesystem::path& tmp) { bc_->Save(tmp / "bc.bin"); });
      return;
    }
    if (!pi_) {
      pi_ = std::make_unique<CvaePolicy>(condition_dim, twin::kPsiSize, config_.cvae,
                                         DeriveSeed(config_.seed, {1000, 0}));
      pi_exp_ = std::make_unique<CvaePolicy>(condition_dim, twin::kPsiSize, config_.cvae,
                                             DeriveSeed(config_.seed, {1000, 1}));
    }
    pi_->Fit(rows(c_task), rows(x_task), DeriveSeed(config_.seed, {1001, it_seed}));
    pi_exp_->Fit(rows(c_exp), rows(x_exp), DeriveSeed(config_.seed, {1002, it_seed}));
  }
  store_.WriteCheckpoint(it, [&](const std::filesystem::path& tmp) {
    if (pi_) {
      pi_->Save(tmp / "pi.bin");
      pi_exp_->Save(tmp / "pi_exp.bin");
    }
  });
}

}  // namespace whirl::learner
