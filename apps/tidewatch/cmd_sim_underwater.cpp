// `tidewatch sim underwater -o DIR --frames N --seed S [-c FILE] [--set k=v]... [--overwrite]`:
// renders the synthetic underwater stream to disk with its ground truth:
//   DIR/images/%06d.png   rendered BGR frames
//   DIR/range/%06d.tiff   float32 metric range along each pixel ray (+inf = open water)
//   DIR/masks/%06d.png    255 = free (range > free_distance_m), 0 = obstacle
//   DIR/frames.jsonl      one object per frame: index, time, camera pose, free fraction, nearest range
//   DIR/world.json        the obstacle primitives of every chunk the sequence passes through
// SIGINT/SIGTERM stop after the current frame; the files written so far are complete.
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "interrupt.hpp"
#include "output_files.hpp"
#include "tidewatch/sim/underwater_stream.hpp"

namespace tidewatch::cli {
namespace {

const bool kConfigRegistered =
    register_config_of<sim::UnderwaterSimConfig>("sim_underwater", "the synthetic underwater stream (`tidewatch sim underwater`, `synthetic[:seed]` inputs)");

struct SimUnderwaterOptions {
  std::string out;
  int frames = 300;
  int seed = -1;
  int first = 0;
  bool overwrite = false;
  ConfigOptions config;
};

std::string numbered(const std::string& dir, int index, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.%s", index, ext);
  return (std::filesystem::path(dir) / name).string();
}

// One line of frames.jsonl: where the camera was and what it saw.
nlohmann::json frame_json(const sim::UnderwaterFrame& frame) {
  double min_range = 0.0;
  cv::minMaxLoc(frame.range_m, &min_range);
  const auto& p = frame.pose;
  return {{"index", frame.index},
          {"time_s", frame.time_s},
          {"position_m", {p.position_m.x(), p.position_m.y(), p.position_m.z()}},
          {"yaw_rad", p.yaw_rad},
          {"pitch_rad", p.pitch_rad},
          {"roll_rad", p.roll_rad},
          {"free_fraction", cv::countNonZero(frame.free_mask) / static_cast<double>(frame.free_mask.total())},
          {"min_range_m", std::isfinite(min_range) ? nlohmann::json(min_range) : nlohmann::json(nullptr)}};
}

sim::UnderwaterSimConfig load_sim_config(const SimUnderwaterOptions& o) {
  sim::UnderwaterSimConfig config = load_config<sim::UnderwaterSimConfig>(o.config);
  if (o.seed >= 0) config.seed = o.seed;
  config.frames = o.frames;
  try {
    config.validate();
  } catch (const ConfigError& e) {
    throw UserError(kExitConfig, e.what());
  }
  return config;
}

int run_sim_underwater(const SimUnderwaterOptions& o) {
  const sim::UnderwaterSimConfig config = load_sim_config(o);
  namespace fs = std::filesystem;
  prepare_output_dir(o.out, o.overwrite);
  const std::string images = make_output_subdir(o.out, "images");
  const std::string ranges = make_output_subdir(o.out, "range");
  const std::string masks = make_output_subdir(o.out, "masks");
  PartialTextFile jsonl((fs::path(o.out) / "frames.jsonl").string());
  install_interrupt_handlers();

  sim::SyntheticUnderwaterStream stream(config);
  stream.seek(o.first);
  Progress progress("sim underwater", config.frames, true);
  sim::UnderwaterFrame frame;
  double x_first = 0.0, x_last = 0.0;
  long done = 0;
  while (!interrupt_requested() && stream.next(frame)) {
    write_image_atomic(numbered(images, frame.index, "png"), frame.bgr);
    write_image_atomic(numbered(ranges, frame.index, "tiff"), frame.range_m);
    write_image_atomic(numbered(masks, frame.index, "png"), frame.free_mask);
    jsonl.write_line(frame_json(frame).dump());
    if (done == 0) x_first = frame.pose.position_m.x();
    x_last = frame.pose.position_m.x();
    progress.update(++done);
  }
  progress.finish();
  jsonl.commit();

  const nlohmann::json world = sim::to_json(stream.field(x_first - config.max_range_m, x_last + config.max_range_m));
  write_file_atomic((fs::path(o.out) / "world.json").string(), world.dump(1) + "\n");
  std::cerr << "sim underwater: " << done << " frames (" << config.width_px << "x" << config.height_px << ", seed "
            << config.seed << ") in " << progress.elapsed_s() << " s -> " << o.out
            << (interrupt_requested() ? " (interrupted)" : "") << "\n";
  return interrupt_requested() ? interrupted_exit_code() : kExitOk;
}

const bool kRegistered = register_command(
    [](CLI::App& parent) {
      auto* sub = parent.add_subcommand("underwater", "render the synthetic underwater stream with ground truth");
      auto o = std::make_shared<SimUnderwaterOptions>();
      sub->add_option("-o,--output", o->out, "output directory")->required();
      sub->add_option("--frames", o->frames, "number of frames to render")->check(CLI::Range(1, 10000000));
      sub->add_option("--seed", o->seed, "scene seed (overrides the config's seed)")->check(CLI::Range(0, 2147483647));
      sub->add_option("--first", o->first, "index of the first frame (time = index / frame_rate_hz)")
          ->check(CLI::Range(0, 100000000));
      sub->add_flag("--overwrite", o->overwrite, "write into a non-empty output directory");
      o->config.add_to(*sub);
      return [o]() { return run_sim_underwater(*o); };
    },
    "sim");

}  // namespace
}  // namespace tidewatch::cli
