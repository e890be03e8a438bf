# Default options of `whirl calibrate solve --config` (the built-in defaults, written out).
# Every key is optional; docs/calibration.md explains each.
huber_sigmas: 3.0            # Huber loss scale, in corner-noise sigmas
outlier_frame_rms_px: 2.0    # a frame is rejected above max(this, outlier_factor x median RMS)
outlier_factor: 4.0
refine_intrinsics: false
intrinsics_prior_focal_fraction: 0.01   # 1σ of the camera_info values when refining
intrinsics_prior_centre_px: 4.0
intrinsics_prior_distortion: 0.05
use_floor: true
max_stddev_m: 0.01           # refuse when any direction of X_BC is worse determined (1σ)
max_stddev_rad: 0.0087       # 0.5 degrees
min_frames: 6
floor:
  stride_px: 4
  max_tilt_rad: 0.17
  min_inliers: 400
  max_points: 200
  max_range_m: 3.0
  systematic_height_m: 0.002 # floor flatness + depth scale after tare calibration
  systematic_tilt_rad: 0.002
  depth_subpixel_px: 0.08    # D415 RMS subpixel disparity error (Intel)
  depth_baseline_m: 0.055    # D415 stereo baseline
