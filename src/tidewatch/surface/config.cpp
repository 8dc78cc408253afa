#include "tidewatch/surface/config.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace tidewatch::surface {

double AboveSurfaceOptions::epsilon_at(double forward_m) const {
  return std::clamp(epsilon_m * forward_m / epsilon_range_m, near_epsilon_m, epsilon_m);
}

namespace {
// The two keys of a WaterClearance, in the current section: `what` describes min_height_m, `at` says
// where sigma_h is taken.
void describe_clearance(ParamList& list, WaterClearance& c, const char* what, const std::string& at) {
  list.add("min_height_m", &c.min_height_m, 0.0, 10.0, "m", what);
  list.add("height_noise_sigmas", &c.height_noise_sigmas, 0.0, 100.0, "1",
           "... and at least this many times the height spread h Z sigma_d / (f b) at " + at);
}
}  // namespace

void SurfaceConfig::describe(ParamList& list) {
  {
    ScopedPrefix s(list, "stereo");
    list.add("matcher", &stereo.matcher, {"bm", "sgbm", "sgbm_3way"},
             "Stereo(ImagePair) of Algorithm 1: OpenCV block matching (paper) or semi-global matching");
    list.add("num_disparities", &stereo.num_disparities, 16, 512, "px", "disparity search range, multiple of 16");
    list.add("min_disparity", &stereo.min_disparity, -256, 256, "px", "smallest disparity searched");
    list.add("block_size_px", &stereo.block_size_px, 1, 51, "px", "matching window side, odd (BM: >= 5)");
    list.add("uniqueness_ratio", &stereo.uniqueness_ratio, 0, 100, "%", "best match margin over the second best");
    list.add("texture_threshold", &stereo.texture_threshold, 0, 1000, "1", "BM: minimum window texture");
    list.add("pre_filter_cap", &stereo.pre_filter_cap, 1, 63, "1", "pre-filter clipping value");
    list.add("speckle_window_size_px", &stereo.speckle_window_size_px, 0, 10000, "px",
             "speckle filter region size; 0 = off");
    list.add("speckle_range_px", &stereo.speckle_range_px, 0.0, 64.0, "px",
             "max disparity difference between neighbours in a speckle (1/16 px steps)");
    list.add("point_stride_px", &stereo.point_stride_px, 1, 16, "px",
             "reproject every n-th pixel in x and y (cloud subsampling)");
  }
  {
    ScopedPrefix s(list, "range");
    list.add("min_range_m", &range.min_range_m, 0.0, 1000.0, "m", "points closer are dropped (paper: 1 m)");
    list.add("max_range_m", &range.max_range_m, 0.1, 1000.0, "m", "points farther are dropped (paper: ~20 m)");
  }
  {
    ScopedPrefix s(list, "imu");
    list.add("use_imu", &imu.use_imu, "constrain the plane fit by the IMU normal; IMU plane as fallback");
    list.add("roll_offset_deg", &imu.mount.roll_offset_deg, -180.0, 180.0, "deg", "camera-to-IMU roll offset");
    list.add("pitch_offset_deg", &imu.mount.pitch_offset_deg, -90.0, 90.0, "deg",
             "camera-to-IMU pitch offset (camera tilted down: negative)");
    list.add("yaw_offset_deg", &imu.mount.yaw_offset_deg, -180.0, 180.0, "deg", "camera-to-IMU yaw offset");
  }
  {
    ScopedPrefix s(list, "plane");
    list.add("max_iterations", &plane.max_iterations, 1, 100000, "1", "RANSAC iteration budget (PlaneFit)");
    list.add("min_iterations", &plane.min_iterations, 1, 100000, "1", "iterations before the adaptive stop");
    list.add("confidence", &plane.confidence, 0.5, 0.999999, "1",
             "p of the stopping rule N = log(1-p)/log(1-w^3)");
    list.add("sample_points", &plane.sample_points, 100, 10000000, "points", "subset RANSAC scores (every k-th in-range point from a seeded start)");
    list.add("inlier_threshold_m", &plane.inlier_threshold_m, 0.005, 2.0, "m", "point-to-plane inlier distance");
    list.add("max_normal_angle_deg", &plane.max_normal_angle_deg, 0.1, 90.0, "deg",
             "candidates farther from the IMU normal are discarded (roll/pitch check)");
    list.add("min_inlier_ratio", &plane.min_inlier_ratio, 0.0, 1.0, "1",
             "SeaSurface OK when inliers/scored >= this; else IMUFit");
    list.add("seed", &plane.seed, 0, 2147483647, "1", "RANSAC random seed (std::mt19937)");
    list.add("camera_height_m", &plane.camera_height_m, 0.01, 100.0, "m",
             "camera above the water (paper: ~0.7 m); IMU-plane offset and height prior");
    list.add("height_prior_tolerance_m", &plane.height_prior_tolerance_m, 0.0, 100.0, "m",
             "without IMU: candidates with |d - camera_height_m| above this are discarded; 0 = off");
    list.add("refine_iterations", &plane.refine_iterations, 0, 10, "1", "least-squares refinement rounds");
  }
  {
    ScopedPrefix s(list, "above");
    list.add("epsilon_m", &above.epsilon_m, 0.0, 10.0, "m", "epsilon: points higher than this are above the surface");
    list.add("near_epsilon_m", &above.near_epsilon_m, 0.0, 10.0, "m",
             "not in the paper: the least epsilon, near the camera; epsilon(f) = clamp(epsilon_m f / epsilon_range_m, "
             "near_epsilon_m, epsilon_m) at forward distance f; = epsilon_m: one epsilon everywhere");
    list.add("epsilon_range_m", &above.epsilon_range_m, 0.1, 1000.0, "m", "epsilon(f) reaches epsilon_m at this forward distance");
    list.add("epsilon_range_focal_baseline_px_m", &above.epsilon_range_focal_baseline_px_m, 0.0, 1e9, "px m",
             "stereo: epsilon_range_m is for a pair with this f b (the synthetic 1278 px pair); with a calibration it is "
             "scaled by f b / this, as the water's height noise grows as 1 / (f b); 0 = no scaling");
    list.add("thin_face_points", &above.thin_face_points, 0.0, 1e9, "points",
             "not in the paper: where a density.min_obstacle_size_m face would bring more points, (f s / Z)^2, the "
             "points above are thinned to this many (kept with share this / (f s / Z)^2) and the required density "
             "is scaled the same way; 0 = off");
  }
  {
    ScopedPrefix s(list, "upright");
    list.add("enabled", &upright.enabled,
             "not in the paper, stereo only: points below the cut on upright surfaces (the disparity rows_px rows "
             "above within max_disparity_change_px) that stand clearly above the water join the points above (a "
             "swimmer's head that rises little more than epsilon)");
    list.add("rows_px", &upright.rows_px, 1, 1000, "px", "the pixel compared with is this many rows above");
    list.add("max_disparity_change_px", &upright.max_disparity_change_px, 0.0, 64.0, "px",
             "upright: the two disparities within this (the water's grow by b / h, 0.29 px, per row)");
    describe_clearance(list, upright.clearance, "at least this above the local water level", "the point's depth");
  }
  {
    ScopedPrefix s(list, "level");
    list.add("enabled", &level.enabled,
             "local water level (not in the paper): cut at epsilon above the water's measured level ahead, "
             "not above the plane");
    list.add("band_m", &level.band_m, 0.1, 100.0, "m", "forward-distance band the level is measured in");
    list.add("window_m", &level.window_m, 0.001, 10.0, "m", "points this close to the plane count as water");
    list.add("peak_window_m", &level.peak_window_m, 0.001, 20.0, "m",
             "a band's level: the mean height in the window this tall that holds the most of its water points");
    list.add("min_band_points", &level.min_band_points, 3, 1000000, "points", "a band with fewer is not used");
    list.add("max_points", &level.max_points, 0, 100000000, "points",
             "the level reads every k-th point of the plane-frame sample, k chosen to read about this many "
             "(0: all)");
    list.add("max_band_weight", &level.max_band_weight, 1.0, 1e9, "points",
             "cap on a band's weight (its point count) in the quadratic fit");
    list.add("max_level_m", &level.max_level_m, 0.0, 10.0, "m",
             "the level is clamped to [0, this] (it raises the cut, never lowers it)");
  }
  {
    ScopedPrefix s(list, "density");
    list.add("voxel_size_m", &density.voxel_size_m, 0.01, 5.0, "m", "voxel edge of the density grid");
    list.add("min_obstacle_size_m", &density.min_obstacle_size_m, 0.01, 20.0, "m",
             "s: smallest obstacle (paper: 20 cm); sets the 3D box filter and required density");
    list.add("required_fraction", &density.required_fraction, 0.0, 10.0, "1",
             "share of the expected points of a size-s obstacle at range Z that a voxel's box must hold");
    list.add("min_required_points", &density.min_required_points, 1, 100000, "points", "floor of the required density");
    list.add("from_calibration", &density_from_calibration,
             "stereo: take focal_px and baseline_m from the calibration");
    list.add("focal_px", &density.focal_px, 1.0, 1e6, "px", "f in (f s / Z)^2 (LIDAR: 1 / angular resolution)");
    list.add("baseline_m", &density.baseline_m, 0.001, 100.0, "m", "b in the depth spread Z^2 sigma_d / (f b)");
    list.add("disparity_noise_px", &density.disparity_noise_px, 0.0, 10.0, "px",
             "sigma_d; 0 = no depth spread (LIDAR)");
    list.add("max_height_m", &density.max_height_m, 0.01, 100.0, "m", "points higher above the water are ignored");
  }
  {
    ScopedPrefix s(list, "objects");
    list.add("connectivity", &objects.connectivity, 6, 26, "1", "FloodFill neighbourhood: 6 or 26");
    list.add("min_points", &objects.min_points, 1, 10000000, "points", "smaller objects are dropped");
    list.add("max_base_height_m", &objects.max_base_height_m, 0.0, 100.0, "m",
             "objects whose lowest point is higher above the water are false stereo matches; 0 = off");
    list.add("merge_gap_m", &objects.merge_gap_m, 0.0, 10.0, "m",
             "flood-fill components closer than this on every axis are merged into one object; 0 = off");
    list.add("max_see_through", &objects.max_see_through, 0.0, 1.0, "1",
             "support test: objects with more than this share of the points on the rays just below them lying "
             "beyond them (water seen under a floating false match) are dropped; 1 = off");
    list.add("min_see_through_rays", &objects.min_see_through_rays, 1, 1000000, "points",
             "support test: fewer points on those rays = no decision (kept)");
    list.add("see_through_tolerance_m", &objects.see_through_tolerance_m, 0.0, 10.0, "m",
             "support test: beyond = farther than the far side + this + 3 dz(Z)");
    list.add("support_sample_points", &objects.support_sample_points, 1000, 10000000, "points",
             "support test (and local water level): every k-th cloud point, k chosen to draw about this many");
    list.add("min_hidden_below", &objects.min_hidden_below, 0.0, 1.0, "1",
             "stereo: an object above max_base_height_m is kept (base set on the water) when at least this "
             "share of the image window below it was matched nearer than it (a nearer obstacle hides its base); 0 = off");
    list.add("min_window_px", &objects.min_window_px, 1, 100000000, "px",
             "stereo: smaller windows below a floating object give no such decision (dropped as floating)");
    list.add("min_rise_angle_deg", &objects.min_rise_angle_deg, 0.0, 89.0, "deg",
             "slope test: components rising away from the camera at less than this angle (least-squares fit "
             "of forward on height) are dropped as false matches on the water; 0 = off");
    list.add("max_rise_angle_deg", &objects.max_rise_angle_deg, 91.0, 180.0, "deg",
             "slope test: components below the camera that come nearer it as they rise, at a rise angle above "
             "this (90 = upright), are dropped as false matches (an overhang with nothing on top); 180 = off");
    list.add("min_rise_correlation", &objects.min_rise_correlation, 0.0, 1.0, "1",
             "slope test: ... only when forward and height correlate at least this much in magnitude (a steady "
             "ramp or overhang)");
    list.add("min_rise_height_m", &objects.min_rise_height_m, 0.0, 100.0, "m",
             "slope test: components with less height from lowest to highest point are not tested");
    list.add("rise_slice_m", &objects.rise_slice_m, 0.0, 100.0, "m",
             "slope test: components are also tested in vertical slices this wide across their bearing, and "
             "failing slices removed (a false patch touching a real obstacle); 0 = whole components only");
  }
  {
    ScopedPrefix s(list, "boxes");
    list.add("min_area_px2", &boxes.min_area_px2, 0.0, 1e8, "px^2", "image boxes smaller than this are dropped");
    list.add("max_overlap_fraction", &boxes.max_overlap_fraction, 0.01, 1.0, "1",
             "a box covered to this share by a box with more points is dropped");
    list.add("overlap_3d_margin_m", &boxes.overlap_3d_margin_m, -1.0, 100.0, "m",
             "... only when the two obstacles' plane-frame footprints grown by this meet; < 0 = image only");
    list.add("footprint_percentile", &boxes.footprint_percentile, 0.0, 49.0, "%",
             "... footprints from this percentile to 100 minus it of the members' lateral and forward "
             "(depth noise stretches far obstacles' min/max); 0 = min/max");
    list.add("top_from_members", &boxes.top_from_members,
             "not in the paper: the box's top at the highest member point's row where that is below the cuboid's "
             "top (the cuboid's near top corners stand higher than any point of an oblique or depth-spread obstacle)");
    list.add("bottom_at_water_level", &boxes.bottom_at_water_level,
             "not in the paper: with extend_to_water, the bottom at the measured local water level (level.*) "
             "under the obstacle's near side instead of the plane");
    list.add("crest_min_aspect", &boxes.crest_min_aspect, 0.0, 1000.0, "1",
             "not in the paper: a box whose obstacle's top is less than above.epsilon_m above the water and that is "
             "more than this many times wider than tall is dropped as a wave crest (swimmers' heads the lowered "
             "near cut finds are about as wide as tall); 0 = off");
    list.add("extend_to_water", &boxes.extend_to_water, "cuboid bottom at the water line (height 0)");
  }
  {
    ScopedPrefix s(list, "reflections");
    list.add("enabled", &reflections.enabled,
             "mirror test (colour left image only): drop a box under a farther obstacle's water line that has "
             "that obstacle's colour blended into the water's");
    list.add("min_range_gap_m", &reflections.min_range_gap_m, 0.0, 100.0, "m",
             "the mirrored obstacle is at least this much farther than the candidate");
    list.add("min_column_overlap", &reflections.min_column_overlap, 0.01, 1.0, "1",
             "share of the candidate's box width under the obstacle's box");
    list.add("max_top_gap_fraction", &reflections.max_top_gap_fraction, 0.0, 10.0, "1",
             "candidate top within this many obstacle box heights (plus top_gap_px) of its bottom");
    list.add("top_gap_px", &reflections.top_gap_px, 0.0, 1000.0, "px", "see max_top_gap_fraction");
    list.add("min_mirror_height_fraction", &reflections.min_mirror_height_fraction, 0.0, 10.0, "1",
             "... and the candidate's box at least this share of the object's box height (a mirror image is about "
             "as tall as its object; shorter ones are swimmers in front of boats); 0 = any height");
    list.add("lower_rows_fraction", &reflections.lower_rows_fraction, 0.01, 1.0, "1",
             "obstacle colour from its members in this lowest share of its box (near the water line)");
    list.add("water_strip_from", &reflections.water_strip_from, 0.0, 10.0, "1",
             "water colour from strips this many candidate box widths off each side ...");
    list.add("water_strip_to", &reflections.water_strip_to, 0.01, 10.0, "1", "... to this many");
    list.add("min_contrast", &reflections.min_contrast, 0.001, 2.0, "1",
             "obstacle-water colour distance (BGR 0-1) under which the test is inconclusive (box kept)");
    list.add("min_colour_share", &reflections.min_colour_share, 0.0, 10.0, "1",
             "t in candidate - water = t (obstacle - water): at least this ...");
    list.add("max_colour_share", &reflections.max_colour_share, 0.0, 10.0, "1", "... and at most this");
    list.add("max_colour_residual", &reflections.max_colour_residual, 0.0, 10.0, "1",
             "residual off that line relative to the obstacle-water distance: at most this");
    list.add("mirror_colour_residual", &reflections.mirror_colour_residual, 0.0, 10.0, "1",
             "... or at most this when the obstacle is a detected one and the box is at least mirror_height_fraction "
             "of its height (a mirror image is as tall as its object)");
    list.add("mirror_height_fraction", &reflections.mirror_height_fraction, 0.01, 10.0, "1",
             "see mirror_colour_residual (swimmers in front of boats: 0.12-0.36 of their height)");
    list.add("use_image_above", &reflections.use_image_above,
             "no detected obstacle in mirror geometry: take the obstacle colour from the image strip above the box");
    list.add("above_rows_fraction", &reflections.above_rows_fraction, 0.01, 10.0, "1",
             "that strip's height as a share of the box height (at least 3 rows)");
    list.add("mix_test", &reflections.mix_test,
             "not in the paper: also a reflection when the candidate's colour is the two-source mix a x obstacle + "
             "b x water (least squares) with a and b in the ranges below and a small residual (an obstacle in front "
             "of a same-coloured one carries no water share)");
    list.add("mix_min_object_share", &reflections.mix_min_object_share, 0.0, 10.0, "1", "a at least this ...");
    list.add("mix_max_object_share", &reflections.mix_max_object_share, 0.0, 10.0, "1",
             "... and at most this (the obstacle's colour is read near its water line, often in shade)");
    list.add("mix_min_water_share", &reflections.mix_min_water_share, 0.0, 10.0, "1", "b at least this ...");
    list.add("mix_max_water_share", &reflections.mix_max_water_share, 0.0, 10.0, "1", "... and at most this");
    list.add("mix_max_residual", &reflections.mix_max_residual, 0.0, 10.0, "1",
             "|candidate - a x obstacle - b x water| / |obstacle - water| at most this");
    list.add("mix_min_sine", &reflections.mix_min_sine, 0.001, 1.0, "1",
             "obstacle and water colours at least this far apart in direction (sine of the angle), else no mix fit");
  }
  {
    ScopedPrefix s(list, "enclosed");
    list.add("enabled", &enclosed.enabled,
             "enclosure test (stereo only): drop a box inside a nearer obstacle's box whose surrounding pixels are "
             "that nearer surface (a patch of wrong disparities on it)");
    list.add("min_cover", &enclosed.min_cover, 0.01, 1.0, "1", "share of the box inside the nearer obstacle's box");
    list.add("ring_px", &enclosed.ring_px, 1, 1000, "px", "width of the ring of pixels read around the box");
    list.add("min_ring_matched", &enclosed.min_ring_matched, 0.0, 1.0, "1",
             "share of the ring matched, else inconclusive (kept)");
    list.add("min_nearer_share", &enclosed.min_nearer_share, 0.01, 1.0, "1",
             "share of the ring's matched pixels nearer than the box's obstacle (by the support test's margin) to drop it");
  }
  {
    ScopedPrefix s(list, "bridge");
    list.add("max_gap_m", &bridge.max_gap_m, 0.01, 100.0, "m", "widest gap bridged, at the larger obstacle's depth");
    list.add("forward_margin_m", &bridge.forward_margin_m, 0.0, 100.0, "m",
             "the two forward extents overlap when each is grown by this");
    list.add("min_row_overlap", &bridge.min_row_overlap, 0.01, 1.0, "1", "shared rows, share of the shorter box's height");
    list.add("max_farther_share", &bridge.max_farther_share, 0.0, 0.99, "1",
             "at most this share of the gap's pixels matched farther than both obstacles (by the support test's margin)");
    list.add("occluded_gaps", &bridge.occluded_gaps,
             "not in the paper, stereo only: join two boxes at one depth across a gap hidden by something nearer "
             "(a boat with a buoy in front of its middle)");
    list.add("min_occluded_share", &bridge.min_occluded_share, 0.01, 1.0, "1",
             "occluded_gaps: at least this share of the gap's pixels matched nearer than both obstacles (by the "
             "support test's margin)");
    list.add("occluder_boxes", &bridge.occluder_boxes,
             "occluded_gaps: an unmatched gap pixel inside the box of a kept obstacle nearer than both counts as hidden "
             "(the plain body of a buoy in front)");
    list.add("min_occluder_cover", &bridge.min_occluder_cover, 0.01, 1.0, "1",
             "occluder_boxes: ... when those boxes cover at least this share of the gap's pixels");
  }
  {
    ScopedPrefix s(list, "skirts");
    list.add("enabled", &skirts.enabled,
             "not in the paper, stereo with a colour image and the mirror test on: the low ends of a tall object (a "
             "reflection patch the flood fill joined to its side) are put to the mirror test on their own and cut off "
             "when judged reflections");
    list.add("min_object_height_m", &skirts.min_object_height_m, 0.0, 100.0, "m",
             "only objects at least this tall above the local water level have skirts");
    list.add("slice_m", &skirts.slice_m, 1e-3, 10.0, "m", "slice width across the viewing direction");
    list.add("max_skirt_height_m", &skirts.max_skirt_height_m, 1e-3, 100.0, "m",
             "a low slice's highest member is at most this above the water ...");
    list.add("max_height_fraction", &skirts.max_height_fraction, 1e-3, 1.0, "1", "... and at most this share of the object's height");
    list.add("min_skirt_width_m", &skirts.min_skirt_width_m, 0.0, 100.0, "m",
             "the run of low slices at an end of the object is a skirt when at least this wide ...");
    list.add("min_skirt_points", &skirts.min_skirt_points, 1, 10000000, "1", "... and holding at least this many members");
  }
  {
    ScopedPrefix s(list, "colour_growth");
    list.add("enabled", &colour_growth.enabled,
             "not in the paper, stereo with a colour image: a kept box is widened sideways over the unmatched pixels "
             "of its obstacle's colour (the plain body block matching leaves unmatched)");
    list.add("max_growth_widths", &colour_growth.max_growth_widths, 0.01, 100.0, "1",
             "at most this many box widths on each side");
    list.add("min_column_share", &colour_growth.min_column_share, 0.01, 1.0, "1",
             "a column joins when this share of its pixels in the lower half of the box's rows is unmatched and of "
             "the obstacle's colour");
    list.add("colour_margin", &colour_growth.colour_margin, 0.01, 1.0, "1",
             "a pixel has the obstacle's colour when closer to it than this many times its contrast with the water");
    list.add("min_contrast", &colour_growth.min_contrast, 0.0, 2.0, "1",
             "obstacle-water colour contrast (0-1 BGR) below which a box is not grown");
  }
  {
    ScopedPrefix s(list, "flanks");
    list.add("enabled", &flanks.enabled,
             "stereo only: an obstacle's lateral extent grows over the matched pixels beside its box at its depth that "
             "stand above the water but below the cut (a swimmer's head found from its top)");
    describe_clearance(list, flanks.clearance, "a flank pixel stands at least this above the water level",
                       "the obstacle's range");
    list.add("min_column_share", &flanks.min_column_share, 1e-6, 1.0, "1",
             "a column beside the box is the obstacle's when this share of the box's rows (and 2 pixels) are flank pixels");
    list.add("max_gap_columns", &flanks.max_gap_columns, 0, 1000, "px", "columns without that the walk crosses");
    list.add("max_growth_m", &flanks.max_growth_m, 0.0, 50.0, "m",
             "the walk's length on each side, at the obstacle's range; 0 = off");
    list.add("fattening_blocks", &flanks.fattening_blocks, 0.0, 0.5, "1",
             "the side is taken this many matcher blocks inside the last flank column (block matching's foreground "
             "fattening reaches half a block)");
  }
}

void SurfaceConfig::validate() const {
  auto wrap = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
  };
  if (!(range.min_range_m < range.max_range_m)) {
    throw ConfigError("range: expected min_range_m < max_range_m, got " + std::to_string(range.min_range_m) +
                      " and " + std::to_string(range.max_range_m));
  }
  if (plane.min_iterations > plane.max_iterations) {
    throw ConfigError("plane: min_iterations " + std::to_string(plane.min_iterations) + " > max_iterations " +
                      std::to_string(plane.max_iterations));
  }
  if (objects.max_base_height_m > 0.0 && objects.max_base_height_m <= above.epsilon_m) {
    throw ConfigError("objects.max_base_height_m = " + std::to_string(objects.max_base_height_m) +
                      ": expected 0 (off) or more than above.epsilon_m = " + std::to_string(above.epsilon_m));
  }
  if (!(above.epsilon_range_m > 0.0 && above.epsilon_range_m <= 1000.0)) {
    throw ConfigError("above.epsilon_range_m = " + std::to_string(above.epsilon_range_m) + ": expected (0, 1000] m");
  }
  if (!(above.near_epsilon_m >= 0.0)) {
    throw ConfigError("above.near_epsilon_m = " + std::to_string(above.near_epsilon_m) + ": expected at least 0");
  }
  if (above.near_epsilon_m > above.epsilon_m) {
    throw ConfigError("above.near_epsilon_m = " + std::to_string(above.near_epsilon_m) +
                      ": expected at most above.epsilon_m = " + std::to_string(above.epsilon_m));
  }
  if (objects.support_sample_points < 1000) {
    throw ConfigError("objects.support_sample_points = " + std::to_string(objects.support_sample_points) +
                      ": expected at least 1000");
  }
  if (objects.connectivity != 6 && objects.connectivity != 26) {
    throw ConfigError("objects.connectivity = " + std::to_string(objects.connectivity) + ": expected 6 or 26");
  }
  wrap([&] { surface::validate(stereo_options()); });
  wrap([&] { surface::validate(plane); });
  wrap([&] { surface::validate(density_options()); });
  wrap([&] { surface::validate(reflections); });
  wrap([&] { surface::validate(enclosed); });
  wrap([&] { surface::validate(bridge); });
  wrap([&] { surface::validate(colour_growth); });
  wrap([&] { surface::validate(skirts); });
  wrap([&] { surface::validate(flanks); });
  wrap([&] { surface::validate(upright); });
  wrap([&] { surface::validate(level); });
}

StereoOptions SurfaceConfig::stereo_options() const {
  StereoOptions s = stereo;
  s.min_range_m = range.min_range_m;
  s.max_range_m = range.max_range_m;
  return s;
}

DensityOptions SurfaceConfig::density_options() const {
  DensityOptions d = density;
  d.max_range_m = range.max_range_m;
  return d;
}

}  // namespace tidewatch::surface
