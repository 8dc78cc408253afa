#include "tidewatch/sim/maritime_config.hpp"

#include <cmath>

namespace tidewatch::sim {

void MaritimeSimConfig::describe(ParamList& list) {
  list.add("seed", &seed, 0, 2147483647, "1", "seed of every random choice (placement, motion, glints, noise)");
  {
    ScopedPrefix s(list, "camera");
    list.add("width_px", &camera.width_px, 64, 4096, "px", "image width (MODD2: 1278)");
    list.add("height_px", &camera.height_px, 48, 4096, "px", "image height (MODD2: 958)");
    list.add("lens_focal_mm", &camera.lens_focal_mm, 0.5, 100.0, "mm", "lens focal length (paper: 3.5 mm)");
    list.add("pixel_pitch_um", &camera.pixel_pitch_um, 0.5, 50.0, "um",
             "pixel pitch at 1278 px width; f_px = focal / pitch * width / 1278");
    list.add("baseline_m", &camera.baseline_m, 0.01, 5.0, "m", "stereo baseline B (paper: 0.20 m)");
    list.add("height_m", &camera.height_m, 0.1, 20.0, "m", "camera height above the mean water level (paper: 0.7 m)");
    list.add("frame_rate_hz", &camera.frame_rate_hz, 0.1, 200.0, "Hz", "frame rate (paper: 10)");
    list.add("sensor_noise", &camera.sensor_noise, 0.0, 30.0, "grey", "sigma of per-pixel image noise");
  }
  {
    ScopedPrefix s(list, "sea");
    list.add("wave_amplitude_m", &sea.wave_amplitude_m, 0.0, 1.0, "m", "amplitude of the dominant swell");
    list.add("wave_length_m", &sea.wave_length_m, 0.2, 200.0, "m", "wavelength of the dominant swell");
    list.add("texture_contrast", &sea.texture_contrast, 0.0, 1.0, "1", "relative amplitude of the sea texture");
    list.add("texture_scale_m", &sea.texture_scale_m, 0.1, 100.0, "m", "wavelength of the coarsest texture octave");
    list.add("glitter", &sea.glitter, 0.0, 1.0, "1", "share of view-consistent sun-glitter specks on the sea");
    list.add("fog_distance_m", &sea.fog_distance_m, 10.0, 100000.0, "m", "haze distance (63% at this range)");
    list.add("shore", &sea.shore, "render a distant coast line");
    list.add("shore_distance_m", &sea.shore_distance_m, 50.0, 10000.0, "m", "distance of the coast line");
  }
  {
    ScopedPrefix s(list, "motion");
    list.add("roll_amplitude_deg", &motion.roll_amplitude_deg, 0.0, 30.0, "deg", "boat roll amplitude");
    list.add("pitch_amplitude_deg", &motion.pitch_amplitude_deg, 0.0, 30.0, "deg", "boat pitch amplitude");
    list.add("yaw_amplitude_deg", &motion.yaw_amplitude_deg, 0.0, 90.0, "deg", "heading oscillation amplitude");
    list.add("roll_period_s", &motion.roll_period_s, 0.5, 100.0, "s", "roll period");
    list.add("pitch_period_s", &motion.pitch_period_s, 0.5, 100.0, "s", "pitch period");
    list.add("imu_noise_deg", &motion.imu_noise_deg, 0.0, 10.0, "deg", "sigma of the IMU error per angle");
  }
  {
    ScopedPrefix s(list, "obstacles");
    list.add("buoys", &obstacles.buoys, 0, 100, "1", "number of buoys");
    list.add("boats", &obstacles.boats, 0, 100, "1", "number of small boats");
    list.add("swimmers", &obstacles.swimmers, 0, 100, "1", "number of swimmers");
    list.add("moving_share", &obstacles.moving_share, 0.0, 1.0, "1", "share of boats and swimmers that move");
    list.add("max_speed_mps", &obstacles.max_speed_mps, 0.3, 20.0, "m/s", "top speed of moving obstacles");
    list.add("min_distance_m", &obstacles.min_distance_m, 1.0, 500.0, "m", "nearest placement range");
    list.add("max_distance_m", &obstacles.max_distance_m, 1.0, 500.0, "m", "farthest placement range");
    list.add("pier", &obstacles.pier, "a long pier along the right side (Fig. 4 limit)");
    list.add("ship", &obstacles.ship, "a large ship across the view at about 18 m");
  }
  {
    ScopedPrefix s(list, "distractors");
    list.add("reflections", &distractors.reflections, "false-stereo mirrored reflections below obstacles");
    list.add("reflection_share", &distractors.reflection_share, 0.0, 1.0, "1", "share of obstacles with one");
    list.add("glint_rate", &distractors.glint_rate, 0.0, 20.0, "1/frame", "new glint clusters per frame");
    list.add("glint_lifetime_frames", &distractors.glint_lifetime_frames, 1, 1000, "frames", "glint lifetime");
    list.add("disparity_factor", &distractors.disparity_factor, 0.0, 10.0, "1",
             "distractor disparity / water disparity (> 1.4: points above 0.2 m)");
  }
  {
    ScopedPrefix s(list, "output");
    list.add("image_format", &output.image_format, {"jpg", "png"}, "image files: jpg (MODD2) or png");
    list.add("jpeg_quality", &output.jpeg_quality, 50, 100, "1", "JPEG quality");
    list.add("imu_units", &output.imu_units, {"deg", "rad"}, "units of imu/%08d.txt");
  }
}

void MaritimeSimConfig::validate() const {
  ParamList list;
  MaritimeSimConfig copy = *this;
  copy.describe(list);
  list.validate();
  if (obstacles.min_distance_m > obstacles.max_distance_m) {
    throw ConfigError("obstacles.min_distance_m = " + std::to_string(obstacles.min_distance_m) +
                      " is above obstacles.max_distance_m = " + std::to_string(obstacles.max_distance_m));
  }
}

double MaritimeSimConfig::focal_px() const {
  return camera.lens_focal_mm / (camera.pixel_pitch_um * 1e-3) * camera.width_px / kMaritimeReferenceWidthPx;
}

double MaritimeSimConfig::horizontal_fov_deg() const {
  return 2.0 * std::atan(0.5 * camera.width_px / focal_px()) * 180.0 / 3.14159265358979323846;
}

std::vector<std::string> MaritimeSimConfig::scenario_names() { return {"open", "empty", "reflections", "pier", "ship"}; }

MaritimeSimConfig MaritimeSimConfig::scenario(const std::string& name) {
  MaritimeSimConfig c;
  if (name == "open") return c;
  if (name == "empty") {
    c.obstacles.buoys = c.obstacles.boats = c.obstacles.swimmers = 0;
    c.distractors.glint_rate = 0.5;
    return c;
  }
  if (name == "reflections") {
    c.distractors.reflection_share = 1.0;
    c.distractors.glint_rate = 1.2;
    c.distractors.glint_lifetime_frames = 4;
    c.sea.glitter = 0.4;
    return c;
  }
  if (name == "pier") {
    c.obstacles.pier = true;
    c.obstacles.boats = 1;
    c.obstacles.buoys = 2;
    return c;
  }
  if (name == "ship") {
    c.obstacles.ship = true;
    c.obstacles.buoys = 2;
    c.obstacles.boats = 1;
    c.obstacles.max_distance_m = 15.0;
    return c;
  }
  std::string names;
  for (const auto& n : scenario_names()) names += " " + n;
  throw ConfigError("scenario '" + name + "': unknown (one of:" + names + ")");
}

}  // namespace tidewatch::sim
