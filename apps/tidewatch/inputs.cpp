#include "inputs.hpp"

#include "cli.hpp"
#include "tidewatch/sim/synthetic_source.hpp"

namespace tidewatch::cli {

std::unique_ptr<io::FrameSource> open_input(const std::string& spec, int frames) {
  try {
    sim::UnderwaterSimConfig sim_config;
    if (sim::parse_synthetic_spec(spec, sim_config.seed)) {
      sim_config.frames = frames;
      return std::make_unique<sim::SyntheticFrameSource>(sim_config);
    }
    return io::open_frame_source(spec);
  } catch (const io::InputError& e) {
    throw UserError(kExitInput, e.what());
  }
}

}  // namespace tidewatch::cli
