#pragma once
// Opens the INPUT argument of the monocular commands: everything io::open_frame_source reads, plus
// the built-in synthetic stream `synthetic[:seed]`.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tidewatch/io/frame_source.hpp"

namespace tidewatch::cli {

/// Throws UserError(kExitInput) with the library's message when the input cannot be opened.
/// `frames` bounds endless inputs (synthetic) when > 0.
std::unique_ptr<io::FrameSource> open_input(const std::string& spec, int frames);

/// Files, directories (their image files, sorted, not recursive) and glob patterns -> one file list, in
/// argument order. Throws UserError(kExitInput) naming `what` and the argument when nothing matches.
std::vector<std::string> expand_inputs(const std::vector<std::string>& args, const std::string& what);

/// Image -> mask pairs, by file stem ("stem") or by position in the lists ("order").
std::vector<std::pair<std::string, std::string>> pair_files(const std::vector<std::string>& images,
                                                            const std::vector<std::string>& masks,
                                                            const std::string& mode);

}  // namespace tidewatch::cli
