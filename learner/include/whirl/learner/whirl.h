#pragma once
/// @file The WHIRL loop (paper, Algorithm 1; docs/learner.md): per iteration and task video, M
/// residual samples ΔΨ around the task's human prior Ψ_k — iteration 0 from N(0, σ²), later from
/// the task policy π or, with probability p, the exploration policy π_exp — each screened in the
/// twin (a rejected one never executes, is recorded with its reason and replaced, up to a budget),
/// the survivors executed on a Robot; cost ‖Φ(V_k) − Φ(R)‖ on agent-agnostic videos; π fitted to
/// the `elites` lowest-cost samples, π_exp to the `elites` that changed the scene most. One π and
/// one π_exp are shared by all tasks (conditioned on c = Φ(V_k)). The learner sees only camera
/// frames, depth and the robot's own joint readings; success labels are recorded for evaluation
/// and never read.
///
/// Every random draw comes from a seed derived from (config seed, iteration, task, sample,
/// attempt) — except the cost's augmentations, which are one set per task (config seed, task),
/// so that all of a task's samples are compared through the same views — and policies are
/// fitted with seeds derived likewise, so a run is a pure function of
/// its config and inputs: an experiment resumed from its store replays the recorded samples (and
/// checks that each matches what it would draw) and continues bit-identically.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "whirl/calibration/camera_model.h"
#include "whirl/common/pose.h"
#include "whirl/learner/agent_agnostic.h"
#include "whirl/learner/experiment_store.h"
#include "whirl/learner/policy.h"
#include "whirl/learner/robot_pool.h"
#include "whirl/learner/video_encoder.h"
#include "whirl/twin/action.h"
#include "whirl/twin/robot.h"
#include "whirl/twin/robot_model.h"
#include "whirl/twin/stretch_ik.h"
#include "whirl/twin/trajectory.h"

namespace whirl::learner {

/// Defaults from the paper where it gives them (M = 30, 10 elites, latent 4, KL 0.0005); the rest
/// documented in docs/learner.md.
struct WhirlConfig {
  /// Iterations in all, iteration 0 (the Gaussian samples around the prior) included.
  int iterations = 3;
  int samples = 30;
  int elites = 10;
  /// p: the probability that a sample of iteration >= 1 comes from π_exp (0: no exploration).
  double explore_probability = 0.3;
  /// Iteration 0: ΔΨ ~ N(0, σ² I) in scaled units. 0.2: 1 cm per waypoint coordinate, 0.06 rad,
  /// 0.1 of the gripper command. The paper gives no value. Chosen by the last iteration's success
  /// on the training instances, WHIRL alone, on validation seeds 100-102 (never a study seed):
  /// σ 0.1 → 60 / 78 / 43 % (drawers / doors / dishwashers), 0.15 → 65 / 77 / 61 %,
  /// 0.2 → 88 / 79 / 58 %, 0.3 → 81 / 78 / 59 %. The price: iteration 0 succeeds less often than
  /// the prior itself (24 / 31 / 15 % at 0.2), and the test instances less (docs/learner.md,
  /// "Choosing σ").
  double sigma = 0.2;
  /// The scaled units per index of Ψ (docs/notation.md): 0.05 m, 0.3 rad, 0.5.
  twin::PsiArray psi_scale = twin::DefaultPsiScale();
  /// Draws per sample: a sample the screen rejects is replaced until one passes or this many
  /// were drawn (then the sample is recorded as not executed).
  int max_attempts = 10;
  /// Mask and inpaint the agents before the cost compares the videos (false: the raw videos; the
  /// paper's "no agent-agnostic objective" ablation, which changes the cost only).
  bool agent_agnostic = true;
  /// Mask and inpaint the robot before the change score (π_exp's signal), whatever
  /// `agent_agnostic` says: the ablation must not change the exploration too. False only where
  /// the robot's frames show no robot (tests with a recording robot).
  bool agent_agnostic_change = true;
  /// Behaviour cloning (the paper's BC baseline): after iteration 0, one L2 regression
  /// (RegressionPolicy) fitted to the elites, and no more fitting; later iterations execute its
  /// prediction. No exploration policy.
  bool behaviour_cloning = false;
  /// Samples per iteration of a task that is only evaluated (WhirlTask::evaluate_only): drawn
  /// as the training tasks' are (Gaussian at iteration 0, then from π, never from π_exp), never
  /// fitted to.
  int test_samples = 10;
  std::uint64_t seed = 0;
  CvaeOptions cvae;
  AugmentOptions augment;
  /// Φ and Φ_f: the built-in representation unless whirl.yaml's `encoder:` names TorchScript
  /// modules.
  EncoderConfig encoder;
  /// Robot mask dilation (px at the robot's frames' size).
  int robot_mask_dilate_px = 2;
  /// The human and each robot video are cut to this many frames, evenly spaced from the first
  /// to the last, before masking and encoding: Φ uses 4 of them, the change score all. At the
  /// simulated robot's 0.5 s a 20 s episode has 41 frames; masking, inpainting and augmenting all
  /// of them cost 0.4 s a sample (bench/bench_whirl), 11 cost a quarter of that.
  int video_frames = 11;
  bool IsValid(std::string* why) const;
};

/// WhirlConfig from YAML (assets/config/whirl.yaml lists every key; all optional, missing ones
/// keep the defaults). Throws std::invalid_argument naming the file and the field for an unknown
/// key, a value of the wrong type or out of range (WhirlConfig::IsValid).
WhirlConfig LoadWhirlConfigYaml(const std::filesystem::path& path);

/// One task as the learner sees it.
struct WhirlTask {
  std::string name;
  /// A test instance: sampled and executed each iteration (WhirlConfig::test_samples) to measure
  /// how the policy generalises, never fitted to.
  bool evaluate_only = false;
  /// Ψ_k, from the human video (prior/prior.h).
  twin::Psi prior;
  /// V_k: the demonstration's frames as they go into Φ — agent-agnostic (MakeHumanVideo) unless
  /// the config says otherwise — at the robot's frames' size.
  std::vector<cv::Mat> human_video;
  /// The robot side: model, IK, start posture and trajectory options for Ψ → trajectory, the
  /// screen's gate, and the robot.
  const twin::RobotModel* robot = nullptr;
  const twin::StretchIk* ik = nullptr;
  Eigen::VectorXd q_start;
  twin::TrajectoryOptions trajectory;
  const twin::SafetyFilter* filter = nullptr;
  twin::Robot* robot_io = nullptr;
  /// Evaluation only (may be null): read after each episode into the record, never used.
  const twin::SuccessJudge* judge = nullptr;
  /// The robot's frames' camera model and the calibration X_BC (estimated on a real robot),
  /// for masking the robot.
  calibration::CameraModel camera;
  Pose X_BC = Pose::Identity();
};

/// The human video for Φ: frames (any size) scaled to `size`; when `agent_agnostic`, the person
/// masked and inpainted: the hands' boxes of `detections` (HumanMask; same frame indices,
/// scaled) and, where given, the person segmentation's masks (PersonMask; same frame indices,
/// any size; an empty Mat or a missing entry: the boxes alone).
std::vector<cv::Mat> MakeHumanVideo(const std::vector<cv::Mat>& frames,
                                    const std::vector<prior::DetectionFrame>& detections,
                                    cv::Size size, bool agent_agnostic,
                                    const std::vector<cv::Mat>& person_masks = {});

/// The robot's video for Φ: its frames, with the robot masked (RobotMask at each frame's joint
/// readings through the task's camera and X_BC) and inpainted when `agent_agnostic`.
std::vector<cv::Mat> AgentAgnosticRobotVideo(const twin::RobotVideo& video, const WhirlTask& task,
                                             int dilate_px, bool agent_agnostic);

/// Progress, after each sample is done (replayed or run): (iteration, task, sample index + 1, of
/// samples). With a pool it is called from the robots' threads, one call at a time.
using WhirlProgress = std::function<void(int, const std::string&, int, int)>;

class Whirl {
 public:
  /// Keeps references. `store` may hold the record of an interrupted run of the same config and
  /// tasks (ExperimentStore::Resume): Train replays it.
  Whirl(const WhirlConfig& config, const VideoEncoder& encoder, ExperimentStore& store);

  /// Runs the iterations not yet complete in the store. Without a pool each task's samples run
  /// one after the other on its robot_io, and a twin::RobotUnavailable stops the run (the
  /// sample recorded as not executed). With a pool (robot_pool.h) an iteration's samples are
  /// dealt to its robots, which execute at once, and a lost robot pauses its tasks only; the
  /// record is appended as samples finish, and sorted by (iteration, task, sample) it is the same
  /// whatever the robots and the order they finish in. Either way the policies are fitted when
  /// every task's samples of the iteration are in. Throws std::invalid_argument for an invalid
  /// config or task, and std::runtime_error when the store's record does not match what this
  /// config draws (another seed or config).
  void Train(const std::vector<WhirlTask>& tasks, const WhirlProgress& progress = {},
             RobotPool* pool = nullptr);

  /// The policies after the last fitted iteration (null before the first fit).
  const CvaePolicy* policy() const { return pi_.get(); }
  const CvaePolicy* exploration_policy() const { return pi_exp_.get(); }
  /// Behaviour cloning's regressor (null unless WhirlConfig::behaviour_cloning, after iteration 0).
  const RegressionPolicy* bc_policy() const { return bc_.get(); }
  /// c = Φ(V) for a human video.
  Eigen::VectorXf Condition(const std::vector<cv::Mat>& human_video) const;

 private:
  struct Executed;
  struct Run;
  // One sample of iteration `it` of task k: its draws, each replayed from the record or screened
  // and executed on `robot`, until one executes or max_attempts were drawn. Safe to call from
  // several threads at once (Run's mutex guards the store, the draws and the screen).
  std::optional<Executed> RunSample(Run& run, int it, int k, int m, twin::Robot& robot,
                                    const twin::SuccessJudge* judge) const;
  // Screens the record's Ψ and, when it passes, executes it on `robot` and scores its video
  // against task k's: fills r's verdict, cost, change and outcome.
  void ScreenAndExecute(Run& run, int k, twin::Robot& robot, const twin::SuccessJudge* judge,
                        std::uint64_t seed, SampleRecord& r) const;
  // M for a training task, test_samples for one only evaluated.
  int SamplesOf(const WhirlTask& task) const;
  // The policies of iteration `it`'s checkpoint, when the store holds one (a resumed run).
  bool LoadCheckpoint(int it);
  // Fits π and π_exp (or behaviour cloning's regressor) to the iteration's executed samples and
  // writes the checkpoint.
  void FitIteration(int it, const std::vector<std::vector<Executed>>& executed,
                    const std::vector<Eigen::VectorXf>& condition);
  // Iteration `it`'s samples of every task, one after the other or dealt to `pool`; per task
  // the executed ones of the training tasks, in sample order.
  std::vector<std::vector<Executed>> RunIteration(Run& run, int it, RobotPool* pool) const;

  const WhirlConfig& config_;
  const VideoEncoder& encoder_;
  ExperimentStore& store_;
  std::unique_ptr<CvaePolicy> pi_, pi_exp_;
  std::unique_ptr<RegressionPolicy> bc_;
};

/// `n` frames evenly spaced from the first to the last (the nearest), or all when there are fewer.
std::vector<cv::Mat> EvenlySpacedFrames(const std::vector<cv::Mat>& frames, int n);

/// A seed from a base and a key (splitmix64 of the mix): the per-sample seeds.
std::uint64_t DeriveSeed(std::uint64_t base, std::initializer_list<std::uint64_t> key);

}  // namespace whirl::learner
