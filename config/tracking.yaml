# --- pipeline: tracking (config/tracking.yaml)
association:
  alpha: 0.5  # alpha of Eq. 1: weight of the centre distance vs. the fingerprint Hellinger distance; 1 = plain Munkres; a number in [0, 1]
  gate_distance_m: 1  # pairs with centres farther apart are not assignable (paper 1 m) [m]; a number in [0.001, 100]
  gate_hellinger: 0.2  # pairs with a larger Hellinger distance (Eq. 2) are not assignable (paper 0.2); off when alpha = 1; a number in [0, 1]
promote_after: 5  # N of section 3.3: potential -> tracked on the N-th consecutive detection (paper 5) [frames]; an integer in [1, 1000]
drop_after: 5  # tracked object removed when its lost counter reaches this many consecutive misses (paper 5) [frames]; an integer in [1, 1000]
solver: hungarian  # assignment: optimal Hungarian (paper) or greedy; one of: hungarian greedy
fingerprint:
  bin_width_m: 1  # depth fingerprint bin width (section 3.4) [m]; a number in [0.001, 10]
  range_m: 2  # depth fingerprint half-width: relative depths in [-range, range] are binned [m]; a number in [0.001, 100]
  clamp_outside: true  # relative depths beyond +-range go to the edge bins (true) or are ignored (false); true or false
kalman:
  enabled: false  # constant-velocity Kalman prediction of each track (not in the paper); true or false
  frame_dt_s: 0.1  # frame period when frames carry no timestamp [s]; a number in [0.0001, 10]
  accel_noise_mps2: 0.5  # process noise: white acceleration std [m/s^2]; a number in [1e-06, 100]
  measurement_noise_m: 0.3  # std of a detection centre in X and Z [m]; a number in [1e-06, 100]
  initial_velocity_std_mps: 2  # prior std of a new track's velocity [m/s]; a number in [1e-06, 100]
ego_motion:
  enabled: false  # rotate track positions by -(IMU yaw change) about the vertical axis before association (not in the paper); true or false
