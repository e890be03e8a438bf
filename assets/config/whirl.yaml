# WHIRL's parameters (docs/learner.md), as `whirl demo --config` reads them: the built-in
# defaults, written out. Every key is optional. Paper: M = 30 samples, 10 elites, CVAE latent 4,
# KL weight 0.0005, 4-layer MLPs; the rest is chosen here (docs/learner.md says why).
iterations: 3               # iteration 0 (Gaussian samples around the prior) included
samples: 30                 # M per task and iteration
elites: 10                  # fitted per task: lowest cost (π), highest change (π_exp)
explore_probability: 0.3    # p: a sample of iteration >= 1 comes from π_exp
sigma: 0.2                  # iteration 0: ΔΨ ~ N(0, σ²) in scaled units (docs/learner.md, "Choosing σ")
psi_scale: [0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.3, 0.3, 0.3, 0.5]  # m, rad, gripper
max_attempts: 10            # draws per sample when the screen rejects
agent_agnostic: true        # mask and inpaint the human and the robot before the cost (false: an ablation)
agent_agnostic_change: true # mask and inpaint the robot before the change score, whatever agent_agnostic says
behaviour_cloning: false    # the BC baseline: one L2 fit to iteration 0's elites, no iteration
test_samples: 10            # per iteration of a test instance (evaluated, never fitted to)
seed: 0
robot_mask_dilate_px: 2
video_frames: 11            # videos cut to this many evenly spaced frames before encoding
cvae:
  hidden: 128
  layers: 4
  latent: 4
  kl_weight: 0.0005
  epochs: 200
  batch: 32
  learning_rate: 0.001
augment:
  copies: 4                 # copy 0 is the video itself
  salt_pepper_fraction: 0.01
  crop_fraction: 0.9
  blur_sigma_px: 1.0
  flips: true
