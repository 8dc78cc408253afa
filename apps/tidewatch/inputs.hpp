#pragma once
// Opens the INPUT argument of the monocular commands: everything io::open_frame_source reads, plus
// the built-in synthetic stream `synthetic[:seed]`.
#include <memory>
#include <string>

#include "tidewatch/io/frame_source.hpp"

namespace tidewatch::cli {

/// Throws UserError(kExitInput) with the library's message when the input cannot be opened.
/// `frames` bounds endless inputs (synthetic) when > 0.
std::unique_ptr<io::FrameSource> open_input(const std::string& spec, int frames);

}  // namespace tidewatch::cli
