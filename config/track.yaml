# --- pipeline: track (config/track.yaml)
surface:
  stereo:
    matcher: bm  # Stereo(ImagePair) of Algorithm 1: OpenCV block matching (paper) or semi-global matching; one of: bm sgbm sgbm_3way
    num_disparities: 128  # disparity search range, multiple of 16 [px]; an integer in [16, 512]
    min_disparity: 0  # smallest disparity searched [px]; an integer in [-256, 256]
    block_size_px: 15  # matching window side, odd (BM: >= 5) [px]; an integer in [1, 51]
    uniqueness_ratio: 10  # best match margin over the second best [%]; an integer in [0, 100]
    texture_threshold: 10  # BM: minimum window texture; an integer in [0, 1000]
    pre_filter_cap: 31  # pre-filter clipping value; an integer in [1, 63]
    speckle_window_size_px: 100  # speckle filter region size; 0 = off [px]; an integer in [0, 10000]
    speckle_range_px: 0.125  # max disparity difference between neighbours in a speckle (1/16 px steps) [px]; a number in [0, 64]
    match_left_band: false  # not in the paper: also match the left image's first min_disparity + num_disparities - 1 columns, which the matchers leave empty (both images padded on the left, the disparity cropped back); true or false
    point_stride_px: 1  # reproject every n-th pixel in x and y (cloud subsampling) [px]; an integer in [1, 16]
  range:
    min_range_m: 1  # points closer are dropped (paper: 1 m) [m]; a number in [0, 1000]
    max_range_m: 20  # points farther are dropped (paper: ~20 m) [m]; a number in [0.1, 1000]
  imu:
    use_imu: true  # constrain the plane fit by the IMU normal; IMU plane as fallback; true or false
    roll_offset_deg: 0  # camera-to-IMU roll offset [deg]; a number in [-180, 180]
    pitch_offset_deg: 0  # camera-to-IMU pitch offset (camera tilted down: negative) [deg]; a number in [-90, 90]
    yaw_offset_deg: 0  # camera-to-IMU yaw offset [deg]; a number in [-180, 180]
  plane:
    max_iterations: 200  # RANSAC iteration budget (PlaneFit); an integer in [1, 100000]
    min_iterations: 100  # iterations before the adaptive stop; an integer in [1, 100000]
    confidence: 0.999  # p of the stopping rule N = log(1-p)/log(1-w^3); a number in [0.5, 0.999999]
    sample_points: 4000  # subset RANSAC scores (every k-th in-range point from a seeded start) [points]; an integer in [100, 10000000]
    inlier_threshold_m: 0.08  # point-to-plane inlier distance [m]; a number in [0.005, 2]
    max_normal_angle_deg: 8  # candidates farther from the IMU normal are discarded (roll/pitch check) [deg]; a number in [0.1, 90]
    min_inlier_ratio: 0.25  # SeaSurface OK when inliers/scored >= this; else IMUFit; a number in [0, 1]
    seed: 1  # RANSAC random seed (std::mt19937); an integer in [0, 2147483647]
    camera_height_m: 0.7  # camera above the water (paper: ~0.7 m); IMU-plane offset and height prior [m]; a number in [0.01, 100]
    height_prior_tolerance_m: 0.5  # without IMU: candidates with |d - camera_height_m| above this are discarded; 0 = off [m]; a number in [0, 100]
    refine_iterations: 2  # least-squares refinement rounds; an integer in [0, 10]
  above:
    epsilon_m: 0.2  # epsilon: points higher than this are above the surface [m]; a number in [0, 10]
    near_epsilon_m: 0.12  # not in the paper: the least epsilon, near the camera; epsilon(f) = clamp(epsilon_m f / epsilon_range_m, near_epsilon_m, epsilon_m) at forward distance f; = epsilon_m: one epsilon everywhere [m]; a number in [0, 10]
    epsilon_range_m: 15  # epsilon(f) reaches epsilon_m at this forward distance [m]; a number in [0.1, 1000]
    epsilon_range_focal_baseline_px_m: 186.6666667  # stereo: epsilon_range_m is for a pair with this f b (the synthetic 1278 px pair); with a calibration it is scaled by f b / this, as the water's height noise grows as 1 / (f b); 0 = no scaling [px m]; a number in [0, 1000000000]
    thin_face_points: 500  # not in the paper: where a density.min_obstacle_size_m face would bring more points, (f s / Z)^2, the points above are thinned to this many (kept with share this / (f s / Z)^2) and the required density is scaled the same way; 0 = off [points]; a number in [0, 1000000000]
  upright:
    enabled: true  # not in the paper, stereo only: points below the cut on upright surfaces (the disparity rows_px rows above within max_disparity_change_px) that stand clearly above the water join the points above (a swimmer's head that rises little more than epsilon); true or false
    rows_px: 8  # the pixel compared with is this many rows above [px]; an integer in [1, 1000]
    max_disparity_change_px: 0.25  # upright: the two disparities within this (the water's grow by b / h, 0.29 px, per row) [px]; a number in [0, 64]
    min_height_m: 0.05  # at least this above the local water level [m]; a number in [0, 10]
    height_noise_sigmas: 3  # ... and at least this many times the height spread h Z sigma_d / (f b) at the point's depth; a number in [0, 100]
  level:
    enabled: true  # local water level (not in the paper): cut at epsilon above the water's measured level ahead, not above the plane; true or false
    band_m: 2  # forward-distance band the level is measured in [m]; a number in [0.1, 100]
    window_m: 0.3  # points this close to the plane count as water [m]; a number in [0.001, 10]
    peak_window_m: 0.06  # a band's level: the mean height in the window this tall that holds the most of its water points [m]; a number in [0.001, 20]
    min_band_points: 12  # a band with fewer is not used [points]; an integer in [3, 1000000]
    max_points: 30000  # the level reads every k-th point of the plane-frame sample, k chosen to read about this many (0: all) [points]; an integer in [0, 100000000]
    max_band_weight: 200  # cap on a band's weight (its point count) in the quadratic fit [points]; a number in [1, 1000000000]
    max_level_m: 0.25  # the level is clamped to [0, this] (it raises the cut, never lowers it) [m]; a number in [0, 10]
  density:
    voxel_size_m: 0.1  # voxel edge of the density grid [m]; a number in [0.01, 5]
    min_obstacle_size_m: 0.2  # s: smallest obstacle (paper: 20 cm); sets the 3D box filter and required density [m]; a number in [0.01, 20]
    required_fraction: 0.25  # share of the expected points of a size-s obstacle at range Z that a voxel's box must hold; a number in [0, 10]
    min_required_points: 4  # floor of the required density [points]; an integer in [1, 100000]
    from_calibration: true  # stereo: take focal_px and baseline_m from the calibration; true or false
    focal_px: 700  # f in (f s / Z)^2 (LIDAR: 1 / angular resolution) [px]; a number in [1, 1000000]
    baseline_m: 0.2  # b in the depth spread Z^2 sigma_d / (f b) [m]; a number in [0.001, 100]
    disparity_noise_px: 0.5  # sigma_d; 0 = no depth spread (LIDAR) [px]; a number in [0, 10]
    max_height_m: 3  # points higher above the water are ignored [m]; a number in [0.01, 100]
  objects:
    connectivity: 26  # FloodFill neighbourhood: 6 or 26; an integer in [6, 26]
    min_points: 10  # smaller objects are dropped [points]; an integer in [1, 10000000]
    max_base_height_m: 0.25  # objects whose lowest point is higher above the water are false stereo matches; 0 = off [m]; a number in [0, 100]
    merge_gap_m: 0.3  # flood-fill components closer than this on every axis are merged into one object; 0 = off [m]; a number in [0, 10]
    max_see_through: 0.15  # support test: objects with more than this share of the points on the rays just below them lying beyond them (water seen under a floating false match) are dropped; 1 = off; a number in [0, 1]
    min_see_through_rays: 10  # support test: fewer points on those rays = no decision (kept) [points]; an integer in [1, 1000000]
    see_through_tolerance_m: 0.1  # support test: beyond = farther than the far side + this + 3 dz(Z) [m]; a number in [0, 10]
    support_slice_m: 0  # support test: a failing object is cut into vertical slices this wide across its bearing, and the slices seen to stand are kept when together they stand (a reflection patch touching a buoy); 0 = whole objects only (default: the slices kept more false patches than buoys) [m]; a number in [0, 100]
    support_sample_points: 30000  # support test (and local water level): every k-th cloud point, k chosen to draw about this many [points]; an integer in [1000, 10000000]
    max_seen_below: 0.3  # stereo: an object above max_base_height_m is kept (base set on the water) when less than this share of the image window below it was matched (a plain hull under a matched cabin); 0 = off; a number in [0, 1]
    min_window_px: 200  # stereo: smaller windows below a floating object give no such decision (dropped as floating) [px]; an integer in [1, 100000000]
    min_hidden_below: 0.5  # stereo: an object above max_base_height_m is also kept (base set on the water) when at least this share of that window was matched nearer than it (a nearer obstacle hides its base); 0 = off; a number in [0, 1]
    max_unseen_growth_m: 6  # stereo: such an object's lateral extent grows over the unmatched body beside the window by at most this on each side; 0 = off [m]; a number in [0, 50]
    min_rise_angle_deg: 18  # slope test: components rising away from the camera at less than this angle (least-squares fit of forward on height) are dropped as false matches on the water; 0 = off [deg]; a number in [0, 89]
    max_rise_angle_deg: 120  # slope test: components below the camera that come nearer it as they rise, at a rise angle above this (90 = upright), are dropped as false matches (an overhang with nothing on top); 180 = off [deg]; a number in [91, 180]
    min_rise_correlation: 0.8  # slope test: ... only when forward and height correlate at least this much in magnitude (a steady ramp or overhang); a number in [0, 1]
    min_rise_height_m: 0.1  # slope test: components with less height from lowest to highest point are not tested [m]; a number in [0, 100]
    rise_slice_m: 0.2  # slope test: components are also tested in vertical slices this wide across their bearing, and failing slices removed (a false patch touching a real obstacle); 0 = whole components only [m]; a number in [0, 100]
  boxes:
    min_area_px2: 25  # image boxes smaller than this are dropped [px^2]; a number in [0, 100000000]
    max_overlap_fraction: 0.5  # a box covered to this share by a box with more points is dropped; a number in [0.01, 1]
    overlap_3d_margin_m: 0.5  # ... only when the two obstacles' plane-frame footprints grown by this meet; < 0 = image only [m]; a number in [-1, 100]
    footprint_percentile: 2  # ... footprints from this percentile to 100 minus it of the members' lateral and forward (depth noise stretches far obstacles' min/max); 0 = min/max [%]; a number in [0, 49]
    top_from_members: true  # not in the paper: the box's top at the highest member point's row where that is below the cuboid's top (the cuboid's near top corners stand higher than any point of an oblique or depth-spread obstacle); true or false
    bottom_at_water_level: true  # not in the paper: with extend_to_water, the bottom at the measured local water level (level.*) under the obstacle's near side instead of the plane; true or false
    crest_min_aspect: 3  # not in the paper: a box whose obstacle's top is less than above.epsilon_m above the water and that is more than this many times wider than tall is dropped as a wave crest (swimmers' heads the lowered near cut finds are about as wide as tall); 0 = off; a number in [0, 1000]
    extend_to_water: true  # cuboid bottom at the water line (height 0); true or false
  reflections:
    enabled: true  # mirror test (colour left image only): drop a box under a farther obstacle's water line that has that obstacle's colour blended into the water's; true or false
    min_range_gap_m: 1  # the mirrored obstacle is at least this much farther than the candidate [m]; a number in [0, 100]
    min_column_overlap: 0.5  # share of the candidate's box width under the obstacle's box; a number in [0.01, 1]
    max_top_gap_fraction: 0.3  # candidate top within this many obstacle box heights (plus top_gap_px) of its bottom; a number in [0, 10]
    top_gap_px: 4  # see max_top_gap_fraction [px]; a number in [0, 1000]
    min_mirror_height_fraction: 0.3  # ... and the candidate's box at least this share of the object's box height (a mirror image is about as tall as its object; shorter ones are swimmers in front of boats); 0 = any height; a number in [0, 10]
    lower_rows_fraction: 0.4  # obstacle colour from its members in this lowest share of its box (near the water line); a number in [0.01, 1]
    water_strip_from: 0.25  # water colour from strips this many candidate box widths off each side ...; a number in [0, 10]
    water_strip_to: 0.75  # ... to this many; a number in [0.01, 10]
    min_contrast: 0.08  # obstacle-water colour distance (BGR 0-1) under which the test is inconclusive (box kept); a number in [0.001, 2]
    min_colour_share: 0.25  # t in candidate - water = t (obstacle - water): at least this ...; a number in [0, 10]
    max_colour_share: 0.9  # ... and at most this; a number in [0, 10]
    max_colour_residual: 0.25  # residual off that line relative to the obstacle-water distance: at most this; a number in [0, 10]
    mirror_colour_residual: 0.45  # ... or at most this when the obstacle is a detected one and the box is at least mirror_height_fraction of its height (a mirror image is as tall as its object); a number in [0, 10]
    mirror_height_fraction: 0.5  # see mirror_colour_residual (swimmers in front of boats: 0.12-0.36 of their height); a number in [0.01, 10]
    use_image_above: true  # no detected obstacle in mirror geometry: take the obstacle colour from the image strip above the box; true or false
    above_rows_fraction: 0.3  # that strip's height as a share of the box height (at least 3 rows); a number in [0.01, 10]
    mix_test: true  # not in the paper: also a reflection when the candidate's colour is the two-source mix a x obstacle + b x water (least squares) with a and b in the ranges below and a small residual (an obstacle in front of a same-coloured one carries no water share); true or false
    mix_min_object_share: 0.6  # a at least this ...; a number in [0, 10]
    mix_max_object_share: 2  # ... and at most this (the obstacle's colour is read near its water line, often in shade); a number in [0, 10]
    mix_min_water_share: 0.12  # b at least this ...; a number in [0, 10]
    mix_max_water_share: 0.5  # ... and at most this; a number in [0, 10]
    mix_max_residual: 0.05  # |candidate - a x obstacle - b x water| / |obstacle - water| at most this; a number in [0, 10]
    mix_min_sine: 0.1  # obstacle and water colours at least this far apart in direction (sine of the angle), else no mix fit; a number in [0.001, 1]
  enclosed:
    enabled: true  # enclosure test (stereo only): drop a box inside a nearer obstacle's box whose surrounding pixels are that nearer surface (a patch of wrong disparities on it); true or false
    min_cover: 0.9  # share of the box inside the nearer obstacle's box; a number in [0.01, 1]
    ring_px: 4  # width of the ring of pixels read around the box [px]; an integer in [1, 1000]
    min_ring_matched: 0.1  # share of the ring matched, else inconclusive (kept); a number in [0, 1]
    min_nearer_share: 0.85  # share of the ring's matched pixels nearer than the box's obstacle (by the support test's margin) to drop it; a number in [0.01, 1]
  bridge:
    enabled: false  # stereo only: a box takes another's at the same depth when the pixels between them do not show the water behind (a plain hull found as two parts); off by default (it joins boats into piers); true or false
    max_gap_m: 3  # widest gap bridged, at the larger obstacle's depth [m]; a number in [0.01, 100]
    forward_margin_m: 0.5  # the two forward extents overlap when each is grown by this [m]; a number in [0, 100]
    min_row_overlap: 0.5  # shared rows, share of the shorter box's height; a number in [0.01, 1]
    max_farther_share: 0.2  # at most this share of the gap's pixels matched farther than both obstacles (by the support test's margin); a number in [0, 0.99]
    min_unmatched_share: 0.4  # ... and at least this share unmatched (the plain body); a number in [0, 1]
    occluded_gaps: true  # stereo only, whether or not enabled: also join two boxes at one depth across a gap hidden by something nearer (a boat with a buoy in front of its middle); true or false
    min_occluded_share: 0.5  # occluded_gaps: at least this share of the gap's pixels matched nearer than both obstacles (by the support test's margin); a number in [0.01, 1]
    occluder_boxes: true  # occluded_gaps: an unmatched gap pixel inside the box of a kept obstacle nearer than both counts as hidden (the plain body of a buoy in front); true or false
    min_occluder_cover: 0.8  # occluder_boxes: ... when those boxes cover at least this share of the gap's pixels; a number in [0.01, 1]
  skirts:
    enabled: true  # not in the paper, stereo with a colour image and the mirror test on: the low ends of a tall object (a reflection patch the flood fill joined to its side) are put to the mirror test on their own and cut off when judged reflections; true or false
    min_object_height_m: 0.6  # only objects at least this tall above the local water level have skirts [m]; a number in [0, 100]
    slice_m: 0.1  # slice width across the viewing direction [m]; a number in [0.001, 10]
    max_skirt_height_m: 0.4  # a low slice's highest member is at most this above the water ... [m]; a number in [0.001, 100]
    max_height_fraction: 0.4  # ... and at most this share of the object's height; a number in [0.001, 1]
    min_skirt_width_m: 0.15  # the run of low slices at an end of the object is a skirt when at least this wide ... [m]; a number in [0, 100]
    min_skirt_points: 10  # ... and holding at least this many members; an integer in [1, 10000000]
  colour_growth:
    enabled: true  # not in the paper, stereo with a colour image: a kept box is widened sideways over the unmatched pixels of its obstacle's colour (the plain body block matching leaves unmatched); true or false
    max_growth_widths: 2  # at most this many box widths on each side; a number in [0.01, 100]
    min_column_share: 0.2  # a column joins when this share of its pixels in the lower half of the box's rows is unmatched and of the obstacle's colour; a number in [0.01, 1]
    colour_margin: 0.5  # a pixel has the obstacle's colour when closer to it than this many times its contrast with the water; a number in [0.01, 1]
    min_contrast: 0.08  # obstacle-water colour contrast (0-1 BGR) below which a box is not grown; a number in [0, 2]
  flanks:
    enabled: true  # stereo only: an obstacle's lateral extent grows over the matched pixels beside its box at its depth that stand above the water but below the cut (a swimmer's head found from its top); true or false
    min_height_m: 0.05  # a flank pixel stands at least this above the water level [m]; a number in [0, 10]
    height_noise_sigmas: 3  # ... and at least this many times the height spread h Z sigma_d / (f b) at the obstacle's range; a number in [0, 100]
    min_column_share: 0.2  # a column beside the box is the obstacle's when this share of the box's rows (and 2 pixels) are flank pixels; a number in [1e-06, 1]
    max_gap_columns: 1  # columns without that the walk crosses [px]; an integer in [0, 1000]
    max_growth_m: 1  # the walk's length on each side, at the obstacle's range; 0 = off [m]; a number in [0, 50]
    fattening_blocks: 0.25  # the side is taken this many matcher blocks inside the last flank column (block matching's foreground fattening reaches half a block); a number in [0, 0.5]
tracking:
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
eval:
  min_iou: 0.5  # minimum IoU of a match (paper 0.5, MODD2 0.15); a number in [1e-06, 1]
  matcher: optimal  # one-to-one matching: optimal (most matches, max IoU) or greedy; one of: optimal greedy
  max_distance_m: 20  # ground truth farther away is ignored (paper 20 m); <= 0 off [m]; a number in [-1, 10000]
  count_unknown_distance: true  # ground truth whose distance is unknown (no depth) is counted (true) or ignored; true or false
  min_box_area_px2: 25  # smaller boxes are dropped (MODD2 25) [px^2]; a number in [0, 10000000]
  max_inside_fraction: 0.8  # reported box dropped when this share of it lies inside a larger one; > 1 off; a number in [0, 2]
  sea_edge_rules: false  # MODD2: ignore reports above the sea edge; count only GT fully below it; true or false
  above_sea_edge_fraction: 0.5  # a reported box is 'mostly above' the sea edge beyond this share of its area; a number in [0, 1]
  duplicate_not_false_positive: false  # MODD2: a second report on an already matched obstacle is not a false positive; true or false
  ignored_ground_truth_absorbs: true  # a report on ignored ground truth (too far, above the sea edge) is not a false positive; true or false
