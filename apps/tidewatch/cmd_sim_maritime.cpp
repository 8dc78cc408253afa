// `tidewatch sim maritime -o DIR --frames N --seed S [--scenario NAME] [-c FILE] [--set k=v]... [--overwrite]`:
// renders a synthetic maritime stereo sequence in the MODD2 layout (docs/maritime_data.md).
#include <iostream>

#include "cli.hpp"
#include "output_files.hpp"
#include "tidewatch/sim/maritime_config.hpp"
#include "tidewatch/sim/maritime_writer.hpp"

namespace tidewatch::cli {
namespace {

const bool kConfigRegistered =
    register_config_of<sim::MaritimeSimConfig>("sim_maritime", "the synthetic maritime stereo sequences (`tidewatch sim maritime`)");

const bool kRegistered = register_command(
    [](CLI::App& parent) {
      auto* sub = parent.add_subcommand("maritime", "synthetic maritime stereo sequence (MODD2 layout) with ground truth");
      struct Opts {
        std::string out;
        int frames = 100;
        int seed = -1;
        std::string scenario = "open";
        bool overwrite = false;
        bool quiet = false;
        ConfigOptions config;
      };
      auto opts = std::make_shared<Opts>();
      sub->add_option("-o,--output", opts->out, "output directory (MODD2 layout)")->required();
      sub->add_option("--frames", opts->frames, "number of frames")->check(CLI::Range(1, 1000000));
      sub->add_option("--seed", opts->seed, "random seed (overrides the config's seed)")->check(CLI::Range(0, 2147483647));
      std::string names;
      for (const auto& n : sim::MaritimeSimConfig::scenario_names()) names += (names.empty() ? "" : ", ") + n;
      sub->add_option("--scenario", opts->scenario, "preset applied before -c/--set: " + names)
          ->check(CLI::IsMember(sim::MaritimeSimConfig::scenario_names()));
      sub->add_flag("--overwrite", opts->overwrite, "allow a non-empty output directory");
      sub->add_flag("-q,--quiet", opts->quiet, "no progress line");
      opts->config.add_to(*sub);
      return [opts]() -> int {
        sim::MaritimeSimConfig config;
        try {
          config = sim::MaritimeSimConfig::scenario(opts->scenario);
        } catch (const ConfigError& e) {
          throw UserError(kExitUsage, e.what());
        }
        ParamList list = describe(config);
        opts->config.apply(list);
        if (opts->seed >= 0) config.seed = opts->seed;
        try {
          config.validate();
        } catch (const ConfigError& e) {
          throw UserError(kExitConfig, e.what());
        }
        prepare_output_dir(opts->out, opts->overwrite);
        Progress progress("sim maritime: frame", opts->frames, !opts->quiet);
        sim::MaritimeWriteResult result;
        try {
          result = sim::write_maritime_sequence(opts->out, config, opts->frames,
                                                [&](int done) { progress.update(done); });
        } catch (const std::runtime_error& e) {
          progress.finish();
          throw UserError(kExitOutput, e.what());
        }
        progress.finish();
        std::cerr << "sim maritime: " << result.frames_written << " frames (" << config.camera.width_px << "x"
                  << config.camera.height_px << ", scenario " << opts->scenario << ", seed " << config.seed << ") -> "
                  << opts->out << "; " << result.obstacle_boxes << " obstacle boxes, " << result.distractor_boxes
                  << " distractor boxes; render " << result.render_seconds / result.frames_written * 1000.0
                  << " ms/frame\n";
        return kExitOk;
      };
    },
    "sim");

}  // namespace
}  // namespace tidewatch::cli
