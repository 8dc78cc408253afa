#include "inputs.hpp"

#include "cli.hpp"

namespace tidewatch::cli {

std::unique_ptr<io::FrameSource> open_input(const std::string& spec, int /*frames*/) {
  try {
    return io::open_frame_source(spec);
  } catch (const io::InputError& e) {
    throw UserError(kExitInput, e.what());
  }
}

}  // namespace tidewatch::cli
