# Underwater monocular pipeline (paper 000). Every key, its unit and range: tidewatch config --dump underwater
frame:
  width_px: 640  # working width; input frames are resized to it [px]; an integer in [64, 4096]
  height_px: 360  # working height [px]; an integer in [36, 4096]
udcp:
  patch_size_px: 15  # patch Omega of Eq. 5-6 at 640 px width (odd after scaling) [px]; an integer in [1, 101]
  global_light: robust  # global light A: robust = mean of the top fraction of J^UDCP without saturated pixels (default), brightest = the paper's brightest J^UDCP pixel; one of: brightest robust
  robust_top_fraction: 0.001  # share of the brightest dark-channel pixels averaged for A (robust); a number in [1e-05, 0.1]
  saturation_level: 250  # robust A ignores pixels with any channel at or above this [8-bit]; an integer in [1, 255]
  t_min: 0.1  # lower clamp of the transmission t_r (Eq. 6); a number in [0.01, 0.5]
  global_light_hold_frames: 0  # 0/1 = A from each frame (paper); N > 1 = per-channel median of the last N frames' A (option, docs/courses.md) [frames]; an integer in [0, 10000]
filter:
  median_size_px: 5  # median kernel on D (paper 5x5), odd: 1, 3 or 5 [px]; an integer in [1, 5]
  gaussian_size_px: 0  # Gaussian kernel on D, odd; 0 = the scaled patch size (paper) [px]; an integer in [0, 101]
segmentation:
  free_fraction_of_A: 0.8  # free if normalised dark channel >= k (i.e. D >= -log(1-k)); section II-B; a number in [0.05, 0.95]
roi:
  radius_px: 20  # safety circle radius r at 640 px width [px]; a number in [1, 200]
  max_candidates: 8  # RoIs tried in area order; an integer in [1, 64]
control:
  kp_surge: 0.5  # K_ps of Eq. 9 [1/D]; a number in [0, 10]
  kp_yaw: 0.8  # K_py of Eq. 9; a number in [0, 10]
  kp_heave: 0.6  # K_ph of Eq. 9; a number in [0, 10]
  stable_escape: true  # average current and previous valid escape point; true or false
  fallback: up  # no valid RoI: up = escape upward (paper), turn = turn in place towards the last escape side, no heave (option, docs/courses.md); one of: up turn
  fallback_yaw: 0.5  # yaw setpoint |u_y| of the turn fallback; a number in [0, 1]
  fallback_surge: 0  # surge setpoint of the turn fallback (< 0 backs away while turning); a number in [-1, 0]
thrusters:
  allocation: [1, 1, 0, 1, -1, 0, 0, 0, 1]  # row-major thrusters x [u_s, u_y, u_h] mixing matrix; a list of 3..48 numbers each in [-10, 10]
  pwm_min_us: 1100  # ESC pulse at full reverse [us]; an integer in [500, 2500]
  pwm_neutral_us: 1500  # ESC pulse at rest [us]; an integer in [500, 2500]
  pwm_max_us: 1900  # ESC pulse at full forward [us]; an integer in [500, 2500]
