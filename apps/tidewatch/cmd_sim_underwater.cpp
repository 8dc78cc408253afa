// `tidewatch sim underwater -o DIR --frames N --seed S [-c FILE] [--set k=v]... [--overwrite]`:
// renders the synthetic underwater stream to disk with its ground truth:
//   DIR/images/%06d.png   rendered BGR frames
//   DIR/range/%06d.tiff   float32 metric range along each pixel ray (+inf = open water)
//   DIR/masks/%06d.png    255 = free (range > free_distance_m), 0 = obstacle
//   DIR/frames.jsonl      one object per frame: index, time, camera pose, free fraction, nearest range
//   DIR/world.json        the obstacle primitives of every chunk the sequence passes through
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "output_files.hpp"
#include "tidewatch/sim/underwater_stream.hpp"

namespace tidewatch::cli {
namespace {

const bool kConfigRegistered =
    register_config_of<sim::UnderwaterSimConfig>("sim_underwater", "the synthetic underwater stream (`tidewatch sim underwater`, `synthetic[:seed]` inputs)");

std::string numbered(const std::string& dir, int index, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.%s", index, ext);
  return (std::filesystem::path(dir) / name).string();
}

void write_or_fail(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw UserError(kExitOutput, path + ": cannot write: " + e.what());
  }
  if (!ok) throw UserError(kExitOutput, path + ": cannot write");
}

const bool kRegistered = register_command(
    [](CLI::App& parent) {
      auto* sub = parent.add_subcommand("underwater", "render the synthetic underwater stream with ground truth");
      struct Opts {
        std::string out;
        int frames = 300;
        int seed = -1;
        int first = 0;
        bool overwrite = false;
        ConfigOptions config;
      };
      auto opts = std::make_shared<Opts>();
      sub->add_option("-o,--output", opts->out, "output directory")->required();
      sub->add_option("--frames", opts->frames, "number of frames to render")->check(CLI::Range(1, 10000000));
      sub->add_option("--seed", opts->seed, "scene seed (overrides the config's seed)")
          ->check(CLI::Range(0, 2147483647));
      sub->add_option("--first", opts->first, "index of the first frame (time = index / frame_rate_hz)")
          ->check(CLI::Range(0, 100000000));
      sub->add_flag("--overwrite", opts->overwrite, "write into a non-empty output directory");
      opts->config.add_to(*sub);
      return [opts]() -> int {
        sim::UnderwaterSimConfig config = load_config<sim::UnderwaterSimConfig>(opts->config);
        if (opts->seed >= 0) config.seed = opts->seed;
        config.frames = opts->frames;
        try {
          config.validate();
        } catch (const ConfigError& e) {
          throw UserError(kExitConfig, e.what());
        }
        namespace fs = std::filesystem;
        prepare_output_dir(opts->out, opts->overwrite);
        const std::string images = (fs::path(opts->out) / "images").string();
        const std::string ranges = (fs::path(opts->out) / "range").string();
        const std::string masks = (fs::path(opts->out) / "masks").string();
        for (const auto& d : {images, ranges, masks}) prepare_output_dir(d, opts->overwrite);
        const std::string jsonl_path = (fs::path(opts->out) / "frames.jsonl").string();
        std::ofstream jsonl(jsonl_path);
        if (!jsonl) throw UserError(kExitOutput, jsonl_path + ": cannot write");

        sim::SyntheticUnderwaterStream stream(config);
        stream.seek(opts->first);
        Progress progress("sim underwater", config.frames, true);
        sim::UnderwaterFrame frame;
        double x_first = 0.0, x_last = 0.0;
        long done = 0;
        while (stream.next(frame)) {
          write_or_fail(numbered(images, frame.index, "png"), frame.bgr);
          write_or_fail(numbered(ranges, frame.index, "tiff"), frame.range_m);
          write_or_fail(numbered(masks, frame.index, "png"), frame.free_mask);
          double min_range = 0.0;
          cv::minMaxLoc(frame.range_m, &min_range);
          const auto& p = frame.pose;
          nlohmann::json j{{"index", frame.index},
                           {"time_s", frame.time_s},
                           {"position_m", {p.position_m.x(), p.position_m.y(), p.position_m.z()}},
                           {"yaw_rad", p.yaw_rad},
                           {"pitch_rad", p.pitch_rad},
                           {"roll_rad", p.roll_rad},
                           {"free_fraction", cv::countNonZero(frame.free_mask) / static_cast<double>(frame.free_mask.total())},
                           {"min_range_m", std::isfinite(min_range) ? nlohmann::json(min_range) : nlohmann::json(nullptr)}};
          jsonl << j.dump() << "\n";
          if (done == 0) x_first = p.position_m.x();
          x_last = p.position_m.x();
          progress.update(++done);
        }
        progress.finish();
        jsonl.close();
        if (!jsonl) throw UserError(kExitOutput, jsonl_path + ": write failed");

        const std::string world_path = (fs::path(opts->out) / "world.json").string();
        std::ofstream world_file(world_path);
        const nlohmann::json world =
            sim::to_json(stream.field(x_first - config.max_range_m, x_last + config.max_range_m));
        world_file << world.dump(1) << "\n";
        if (!world_file) throw UserError(kExitOutput, world_path + ": cannot write");
        std::cerr << "sim underwater: " << done << " frames (" << config.width_px << "x" << config.height_px
                  << ", seed " << config.seed << ") in " << progress.elapsed_s() << " s -> " << opts->out << "\n";
        return kExitOk;
      };
    },
    "sim");

}  // namespace
}  // namespace tidewatch::cli
