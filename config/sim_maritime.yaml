# --- pipeline: sim_maritime (config/sim_maritime.yaml)
seed: 1  # seed of every random choice (placement, motion, glints, noise); an integer in [0, 2147483647]
camera:
  width_px: 1278  # image width (MODD2: 1278) [px]; an integer in [64, 4096]
  height_px: 958  # image height (MODD2: 958) [px]; an integer in [48, 4096]
  lens_focal_mm: 3.5  # lens focal length (paper: 3.5 mm) [mm]; a number in [0.5, 100]
  pixel_pitch_um: 3.75  # pixel pitch at 1278 px width; f_px = focal / pitch * width / 1278 [um]; a number in [0.5, 50]
  baseline_m: 0.2  # stereo baseline B (paper: 0.20 m) [m]; a number in [0.01, 5]
  height_m: 0.7  # camera height above the mean water level (paper: 0.7 m) [m]; a number in [0.1, 20]
  frame_rate_hz: 10  # frame rate (paper: 10) [Hz]; a number in [0.1, 200]
  sensor_noise: 1.5  # sigma of per-pixel image noise [grey]; a number in [0, 30]
sea:
  wave_amplitude_m: 0.05  # amplitude of the dominant swell [m]; a number in [0, 1]
  wave_length_m: 4  # wavelength of the dominant swell [m]; a number in [0.2, 200]
  texture_contrast: 0.6  # relative amplitude of the sea texture; a number in [0, 1]
  texture_scale_m: 3  # wavelength of the coarsest texture octave [m]; a number in [0.1, 100]
  glitter: 0.25  # share of view-consistent sun-glitter specks on the sea; a number in [0, 1]
  fog_distance_m: 400  # haze distance (63% at this range) [m]; a number in [10, 100000]
  shore: true  # render a distant coast line; true or false
  shore_distance_m: 350  # distance of the coast line [m]; a number in [50, 10000]
motion:
  roll_amplitude_deg: 3  # boat roll amplitude [deg]; a number in [0, 30]
  pitch_amplitude_deg: 2  # boat pitch amplitude [deg]; a number in [0, 30]
  yaw_amplitude_deg: 1  # heading oscillation amplitude [deg]; a number in [0, 90]
  roll_period_s: 4  # roll period [s]; a number in [0.5, 100]
  pitch_period_s: 3  # pitch period [s]; a number in [0.5, 100]
  imu_noise_deg: 0.2  # sigma of the IMU error per angle [deg]; a number in [0, 10]
obstacles:
  buoys: 3  # number of buoys; an integer in [0, 100]
  boats: 2  # number of small boats; an integer in [0, 100]
  swimmers: 1  # number of swimmers; an integer in [0, 100]
  moving_share: 0.4  # share of boats and swimmers that move; a number in [0, 1]
  max_speed_mps: 1.5  # top speed of moving obstacles [m/s]; a number in [0.3, 20]
  min_distance_m: 4  # nearest placement range [m]; a number in [1, 500]
  max_distance_m: 22  # farthest placement range [m]; a number in [1, 500]
  pier: false  # a long pier along the right side (Fig. 4 limit); true or false
  ship: false  # a large ship across the view at about 18 m; true or false
distractors:
  reflections: true  # false-stereo mirrored reflections below obstacles; true or false
  reflection_share: 0.5  # share of obstacles with one; a number in [0, 1]
  glint_rate: 0.3  # new glint clusters per frame [1/frame]; a number in [0, 20]
  glint_lifetime_frames: 3  # glint lifetime [frames]; an integer in [1, 1000]
  disparity_factor: 2.5  # distractor disparity / water disparity at its top edge (> 1.4: points above 0.2 m); a number in [0, 10]
  base_disparity_factor: 1.2  # distractor disparity / water disparity at its bottom edge (linear in between); a number in [0, 10]
  factor_jitter: 0.2  # relative +- jitter of both factors per distractor; a number in [0, 0.9]
output:
  image_format: jpg  # image files: jpg (MODD2) or png; one of: jpg png
  jpeg_quality: 95  # JPEG quality; an integer in [50, 100]
  imu_units: deg  # units of imu/%08d.txt; one of: deg rad
  write_raw: false  # also write distorted raw frames/ (rectification stored in calibration.yaml); true or false
  raw_distortion_k1: -0.1  # radial distortion k1 of the raw cameras; a number in [-0.5, 0.5]
  raw_rotation_deg: 0.8  # raw camera rotation from its rectified view [deg]; a number in [0, 10]
