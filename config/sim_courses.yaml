# --- pipeline: sim_courses (config/sim_courses.yaml)
vehicle:
  dynamics:
    mass_kg: 2.6  # m, vehicle mass (neutrally buoyant) [kg]; a number in [0.1, 1000]
    added_mass_surge_kg: 1.3  # X_u', added mass in surge [kg]; a number in [0, 1000]
    added_mass_sway_kg: 2.6  # Y_v', added mass in sway [kg]; a number in [0, 1000]
    added_mass_heave_kg: 2.6  # Z_w', added mass in heave [kg]; a number in [0, 1000]
    yaw_inertia_kg_m2: 0.03  # I_z, moment of inertia about z [kg m^2]; a number in [0.0001, 100]
    added_yaw_inertia_kg_m2: 0.01  # N_r', added inertia in yaw [kg m^2]; a number in [0, 100]
    linear_drag_surge_n_s_per_m: 4  # d1_u, linear surge drag [N s/m]; a number in [0, 1000]
    quadratic_drag_surge_n_s2_per_m2: 12  # d2_u, quadratic surge drag [N s^2/m^2]; a number in [0, 1000]
    linear_drag_sway_n_s_per_m: 8  # d1_v, linear sway drag [N s/m]; a number in [0, 1000]
    quadratic_drag_sway_n_s2_per_m2: 30  # d2_v, quadratic sway drag [N s^2/m^2]; a number in [0, 1000]
    linear_drag_heave_n_s_per_m: 5  # d1_w, linear heave drag [N s/m]; a number in [0, 1000]
    quadratic_drag_heave_n_s2_per_m2: 20  # d2_w, quadratic heave drag [N s^2/m^2]; a number in [0, 1000]
    linear_drag_yaw_n_m_s: 0.1  # d1_r, linear yaw drag [N m s/rad]; a number in [0, 100]
    quadratic_drag_yaw_n_m_s2: 0.3  # d2_r, quadratic yaw drag [N m s^2/rad^2]; a number in [0, 100]
    max_forward_thrust_n: 4  # thrust of one thruster at command +1 [N]; a number in [0, 1000]
    max_reverse_thrust_n: 3  # thrust of one thruster at command -1 [N]; a number in [0, 1000]
    yaw_arm_m: 0.1  # lateral offset of the horizontal thrusters (yaw lever) [m]; a number in [0, 5]
    net_buoyancy_n: 0  # B, buoyancy minus weight, > 0 floats up [N]; a number in [-1000, 1000]
    surface_z_m: 0  # world z of the water surface [m]; a number in [-1000, 1000]
    step_s: 0.005  # fixed integration step (RK4) [s]; a number in [0.0001, 0.1]
  thrusters:
    allocation: [1, 1, 0, 1, -1, 0, 0, 0, 1]  # row-major thrusters x [u_s, u_y, u_h] mixing matrix = thruster geometry (same as underwater.thrusters); a list of 3..48 numbers each in [-10, 10]
    pwm_min_us: 1100  # ESC pulse at full reverse [us]; an integer in [500, 2500]
    pwm_neutral_us: 1500  # ESC pulse at rest [us]; an integer in [500, 2500]
    pwm_max_us: 1900  # ESC pulse at full forward [us]; an integer in [500, 2500]
  failsafe_timeout_s: 3  # pilot-input failsafe: neutral thrust after this long without MANUAL_CONTROL (ArduSub FS_PILOT_TIMEOUT 3 s) [s]; a number in [0.05, 60]
  system_id: 1  # this vehicle's MAVLink system id (SYSID_THISMAV); an integer in [1, 255]
render:
  seed: 1  # seed of scene, path, particles and sensor noise; an integer in [0, 2147483647]
  frames: 0  # frames the stream yields; 0 = endless; an integer in [0, 100000000]
  width_px: 320  # image width (paper: 640x360) [px]; an integer in [16, 4096]
  height_px: 180  # image height [px]; an integer in [9, 4096]
  hfov_deg: 80  # horizontal field of view of the pinhole camera [deg]; a number in [10, 150]
  speed_mps: 0.5  # camera speed along the corridor path [m/s]; a number in [0, 5]
  frame_rate_hz: 30  # frame rate; stream time of frame i is i / rate [Hz]; a number in [1, 240]
  look_around_deg: 60  # amplitude of the slow yaw sweep about the heading [deg]; a number in [0, 80]
  look_around_period_s: 20  # period of the yaw sweep [s]; a number in [1, 600]
  eta_bgr_per_m: [0.24, 0.2, 0.65]  # attenuation coefficient eta per channel B, G, R (Eq. 2) [1/m]; a list of 3..3 numbers each in [0, 5]
  global_light_bgr: [0.62, 0.58, 0.14]  # veiling (global) light A per channel B, G, R as a fraction of full scale (Eq. 3-4); a list of 3..3 numbers each in [0, 1]
  illumination: 1.6  # sunlight just below the surface (J = albedo * light); a number in [0, 10]
  ambient_fraction: 0.45  # diffuse share of the light (reaches surfaces facing down); a number in [0, 1]
  flicker_amplitude: 0.08  # relative amplitude of the global light flicker; a number in [0, 0.9]
  flicker_period_s: 2.7  # main period of the flicker [s]; a number in [0.05, 1000]
  caustics_amplitude: 0.25  # relative amplitude of caustics on upward surfaces; a number in [0, 1]
  caustics_scale_m: 0.8  # spatial period of the caustic pattern [m]; a number in [0.05, 20]
  caustics_period_s: 1.9  # temporal period of the caustic pattern [s]; a number in [0.05, 1000]
  caustics_depth_m: 6  # caustics fade as exp(-depth below surface / this) [m]; a number in [0.1, 1000]
  particles: true  # draw suspended particles (marine snow); true or false
  particle_density_per_m3: 4  # particles per cubic metre [1/m^3]; a number in [0, 200]
  particle_max_range_m: 4  # particles farther than this are not drawn [m]; a number in [0.1, 20]
  particle_radius_m: 0.006  # particle blob radius [m]; a number in [0.0005, 0.1]
  particle_albedo: 0.9  # particle reflectance (all channels); a number in [0, 1]
  particle_sink_mps: 0.03  # particle sinking speed [m/s]; a number in [0, 1]
  noise_sigma_dn: 2  # std-dev of additive sensor noise, 8-bit levels [DN]; a number in [0, 50]
  free_distance_m: 8  # ground truth: a pixel is free when its ray hits nothing within this distance [m]; a number in [0.1, 1000]
  max_range_m: 25  # rays are cast this far; beyond, range_m is +inf [m]; a number in [1, 10000]
  altitude_m: 3  # mean camera height above the seabed [m]; a number in [0.3, 100]
  water_depth_m: 6  # seabed depth below the surface [m]; a number in [0.5, 200]
  seabed: true  # render a seabed plane; true or false
  pillar_density_per_100m2: 1.2  # pillars per 100 m^2 [1/100m^2]; a number in [0, 50]
  rock_density_per_100m2: 2.5  # rock clusters per 100 m^2 [1/100m^2]; a number in [0, 50]
  wall_spacing_m: 18  # mean distance between cross walls (0 = none) [m]; a number in [0, 1000]
  gap_width_m: 3  # width of the gap on the path in each cross wall [m]; a number in [0.5, 50]
  side_wall_offset_m: 4.5  # canyon walls either side of the path (0 = none) [m]; a number in [0, 100]
  path_clearance_m: 1.3  # no obstacle closer than this to the camera path [m]; a number in [0.2, 50]
  bright_fraction: 0  # share of obstacles bright in every channel; a number in [0, 1]
  chunk_length_m: 60  # the endless field is generated in chunks this long [m]; a number in [10, 10000]
course:
  length_m: 30  # start at x = 0, goal at x = length_m [m]; a number in [5, 1000]
  half_width_m: 6  # side walls at y = +-half_width_m [m]; a number in [1, 100]
  seabed_z_m: -5  # seabed height [m]; a number in [-100, -0.5]
  cruise_z_m: -2.5  # start and goal height [m]; a number in [-100, -0.1]
  pillar_density_per_100m2: 3  # pillars [1/100m^2]; a number in [0, 50]
  rock_density_per_100m2: 2  # rock clusters [1/100m^2]; a number in [0, 50]
  walls_with_gaps: 2  # cross walls with one gap each; an integer in [0, 20]
  gap_width_m: 2.5  # gap width in a cross wall [m]; a number in [0.5, 20]
  dead_ends: 1  # U-shaped pockets open towards the start; an integer in [0, 20]
  vehicle_radius_m: 0.4  # passable path radius guaranteed [m]; a number in [0.05, 5]
  bright_fraction: 0  # share of obstacles bright in every channel (they break the UDCP prior); a number in [0, 1]
pool:
  radius_m: 1.5  # pool radius (paper: 1.5 m) [m]; a number in [0.5, 50]
  depth_m: 0.5  # water depth (paper: 0.5 m) [m]; a number in [0.2, 20]
  cones: 4  # traffic cones on the floor; an integer in [0, 50]
frame_rate_hz: 10  # camera frames per second of simulated time [Hz]; a number in [0.5, 120]
vehicle_radius_m: 0.25  # collision sphere radius [m]; a number in [0.01, 5]
camera_forward_m: 0.15  # camera position ahead of the vehicle centre [m]; a number in [-1, 1]
goal_radius_m: 1  # reaching the goal within this ends the flight [m]; a number in [0.05, 100]
duration_s: 110  # simulated time limit of one flight (timeout) [s]; a number in [0.1, 100000]
goal_rule: line  # goal reached: line = crossed the finish line goal_radius_m before the goal, horizontal / sphere = within goal_radius_m of it in the plane / in 3D; one of: line horizontal sphere
stall_window_s: 20  # stall rule window (0 = off) [s]; a number in [0, 100000]
stall_distance_m: 0.5  # stalled: moved less than this over the window [m]; a number in [0, 100]
pool_vehicle_radius_m: 0.1  # collision sphere in the pool [m]; a number in [0.01, 0.24]
pool_goal_radius_m: 0  # goal radius in the pool (0 = no goal) [m]; a number in [0, 10]
pool_duration_s: 60  # simulated time in the pool [s]; a number in [0.1, 100000]
udcp:
  frame:
    width_px: 320  # working width; input frames are resized to it [px]; an integer in [64, 4096]
    height_px: 180  # working height [px]; an integer in [36, 4096]
    analysis_step: 1  # 1 = paper; 2 or 4 = stages after the patch minimum on every N-th pixel (faster, coarser) [px]; an integer in [1, 4]
  udcp:
    patch_size_px: 15  # patch Omega of Eq. 5-6 at 640 px width (odd after scaling) [px]; an integer in [1, 101]
    global_light: robust  # global light A: robust = mean of the top fraction of J^UDCP without saturated pixels (default), brightest = the paper's brightest J^UDCP pixel; one of: brightest robust
    robust_top_fraction: 0.001  # share of the brightest dark-channel pixels averaged for A (robust); a number in [1e-05, 0.1]
    saturation_level: 250  # robust A ignores pixels with any channel at or above this [8-bit]; an integer in [1, 255]
    t_min: 0.1  # lower clamp of the transmission t_r (Eq. 6); a number in [0.01, 0.5]
    global_light_hold_frames: 0  # 0/1 = A from each frame (paper); N > 1 = per-channel median of the last N frames' A [frames]; an integer in [0, 10000]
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
    fallback: up  # no valid RoI: up = escape upward (paper), turn = turn in place towards the last escape side, no heave; one of: up turn
    fallback_yaw: 0.5  # yaw setpoint |u_y| of the turn fallback; a number in [0, 1]
    fallback_surge: 0  # surge setpoint of the turn fallback (< 0 backs away while turning); a number in [-1, 0]
  thrusters:
    allocation: [1, 1, 0, 1, -1, 0, 0, 0, 1]  # row-major thrusters x [u_s, u_y, u_h] mixing matrix; a list of 3..48 numbers each in [-10, 10]
    pwm_min_us: 1100  # ESC pulse at full reverse [us]; an integer in [500, 2500]
    pwm_neutral_us: 1500  # ESC pulse at rest [us]; an integer in [500, 2500]
    pwm_max_us: 1900  # ESC pulse at full forward [us]; an integer in [500, 2500]
udcp_improved:
  frame:
    width_px: 320  # working width; input frames are resized to it [px]; an integer in [64, 4096]
    height_px: 180  # working height [px]; an integer in [36, 4096]
    analysis_step: 1  # 1 = paper; 2 or 4 = stages after the patch minimum on every N-th pixel (faster, coarser) [px]; an integer in [1, 4]
  udcp:
    patch_size_px: 15  # patch Omega of Eq. 5-6 at 640 px width (odd after scaling) [px]; an integer in [1, 101]
    global_light: robust  # global light A: robust = mean of the top fraction of J^UDCP without saturated pixels (default), brightest = the paper's brightest J^UDCP pixel; one of: brightest robust
    robust_top_fraction: 0.001  # share of the brightest dark-channel pixels averaged for A (robust); a number in [1e-05, 0.1]
    saturation_level: 250  # robust A ignores pixels with any channel at or above this [8-bit]; an integer in [1, 255]
    t_min: 0.1  # lower clamp of the transmission t_r (Eq. 6); a number in [0.01, 0.5]
    global_light_hold_frames: 0  # 0/1 = A from each frame (paper); N > 1 = per-channel median of the last N frames' A [frames]; an integer in [0, 10000]
  filter:
    median_size_px: 5  # median kernel on D (paper 5x5), odd: 1, 3 or 5 [px]; an integer in [1, 5]
    gaussian_size_px: 0  # Gaussian kernel on D, odd; 0 = the scaled patch size (paper) [px]; an integer in [0, 101]
  segmentation:
    free_fraction_of_A: 0.8  # free if normalised dark channel >= k (i.e. D >= -log(1-k)); section II-B; a number in [0.05, 0.95]
  roi:
    radius_px: 35  # safety circle radius r at 640 px width [px]; a number in [1, 200]
    max_candidates: 8  # RoIs tried in area order; an integer in [1, 64]
  control:
    kp_surge: 0.5  # K_ps of Eq. 9 [1/D]; a number in [0, 10]
    kp_yaw: 0.8  # K_py of Eq. 9; a number in [0, 10]
    kp_heave: 0.6  # K_ph of Eq. 9; a number in [0, 10]
    stable_escape: true  # average current and previous valid escape point; true or false
    fallback: up  # no valid RoI: up = escape upward (paper), turn = turn in place towards the last escape side, no heave; one of: up turn
    fallback_yaw: 0.5  # yaw setpoint |u_y| of the turn fallback; a number in [0, 1]
    fallback_surge: 0  # surge setpoint of the turn fallback (< 0 backs away while turning); a number in [-1, 0]
  thrusters:
    allocation: [1, 1, 0, 1, -1, 0, 0, 0, 1]  # row-major thrusters x [u_s, u_y, u_h] mixing matrix; a list of 3..48 numbers each in [-10, 10]
    pwm_min_us: 1100  # ESC pulse at full reverse [us]; an integer in [500, 2500]
    pwm_neutral_us: 1500  # ESC pulse at rest [us]; an integer in [500, 2500]
    pwm_max_us: 1900  # ESC pulse at full forward [us]; an integer in [500, 2500]
superpixel:
  frame:
    width_px: 320  # working width; input frames are resized to it [px]; an integer in [64, 4096]
    height_px: 180  # working height [px]; an integer in [36, 4096]
  slic:
    algorithm: SLICO  # OpenCV ximgproc SLIC variant ([13]); one of: SLIC SLICO MSLIC
    scale: 0.5  # share of the working size SLIC runs on ([12]: low resolution); a number in [0.1, 1]
    presmooth_px: 3  # Gaussian kernel before Lab/SLIC, odd; 0 = off [px]; an integer in [0, 15]
    region_size_px: 5  # average superpixel side S in the SLIC image [px]; an integer in [4, 200]
    ruler: 10  # SLIC compactness m (SLICO adapts it); a number in [0.1, 100]
    iterations: 10  # SLIC iterations; an integer in [1, 50]
    min_element_size_percent: 25  # merge superpixels smaller than this share of the average; 0 = off [%]; an integer in [0, 100]
  features:
    lightness_weight: 1  # weight w_L on CIE L in the feature (w_L L, a, b); a number in [0, 2]
  training:
    free_share_min: 0.9  # free example if this share is free; a number in [0.5, 1]
    obstacle_share_max: 0.1  # obstacle example if at most this share is free; a number in [0, 0.5]
    prototypes: 8  # k free-water prototypes (k-means); an integer in [1, 64]
    kmeans_iterations: 50  # Lloyd iterations at most; an integer in [1, 1000]
    seed: 1  # seed of the k-means++ initialisation; an integer in [0, 2147483647]
  classify:
    ssd_threshold_scale: 1  # multiplies the trained SSD threshold tau: free if SSD <= tau * scale; a number in [0.1, 10]
  escape:
    radius_px: 20  # safety circle radius r at 640 px width [px]; a number in [1, 200]
    region: largest  # centre of mass of connected free regions by area, or of all free pixels; one of: largest all
    max_candidates: 8  # regions tried in area order; an integer in [1, 64]
    require_circle_free: true  # the circle of radius r at the centre of mass must lie in free pixels; true or false
    surge_error: 1.609  # e_x of Eq. 8 for a valid escape (no depth map) [D]; a number in [0, 10]
straight:
  surge: 1  # surge setpoint of the going-straight method; a number in [-1, 1]
superpixel_training:
  seed: 1000000  # first course seed of the superpixel training views (keep apart from --seed .. --seed + n); an integer in [0, 2147483647]
  frames: 24  # superpixel training views; an integer in [1, 1000]
