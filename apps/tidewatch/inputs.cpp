#include "inputs.hpp"

#include <filesystem>
#include <map>

#include "cli.hpp"
#include "tidewatch/link/sim_vehicle_source.hpp"
#include "tidewatch/sim/synthetic_source.hpp"

namespace tidewatch::cli {

std::unique_ptr<io::FrameSource> open_input(const std::string& spec, int frames) {
  try {
    sim::UnderwaterSimConfig sim_config;
    if (sim::parse_synthetic_spec(spec, sim_config.seed)) {
      sim_config.frames = frames;
      return std::make_unique<sim::SyntheticFrameSource>(sim_config);
    }
    if (link::is_sim_vehicle_spec(spec)) return std::make_unique<link::SimVehicleFrameSource>(spec);
    return io::open_frame_source(spec);
  } catch (const io::InputError& e) {
    throw UserError(kExitInput, e.what());
  }
}

std::vector<std::string> expand_inputs(const std::vector<std::string>& args, const std::string& what) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  for (const auto& arg : args) {
    std::error_code ec;
    const bool pattern = arg.find_first_of("*?[") != std::string::npos;
    if (fs::is_directory(arg, ec) || (pattern && !fs::exists(arg, ec))) {
      const auto files = io::list_images(arg);
      if (files.empty()) {
        throw UserError(kExitInput, what + ": " + (pattern ? "pattern '" : "directory '") + arg + "' " +
                                        (pattern ? "matches no image file" : "holds no image files"));
      }
      out.insert(out.end(), files.begin(), files.end());
    } else if (fs::exists(arg, ec)) {
      out.push_back(arg);
    } else {
      throw UserError(kExitInput, what + ": '" + arg + "' does not exist");
    }
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> pair_files(const std::vector<std::string>& images,
                                                            const std::vector<std::string>& masks,
                                                            const std::string& mode) {
  namespace fs = std::filesystem;
  std::vector<std::pair<std::string, std::string>> pairs;
  if (mode == "order") {
    if (images.size() != masks.size()) {
      throw UserError(kExitInput, std::to_string(images.size()) + " images but " + std::to_string(masks.size()) +
                                      " masks (--pair order needs equal counts)");
    }
    for (std::size_t i = 0; i < images.size(); ++i) pairs.emplace_back(images[i], masks[i]);
    return pairs;
  }
  std::map<std::string, std::string> by_stem;
  for (const auto& m : masks) {
    const std::string stem = fs::path(m).stem().string();
    if (!by_stem.emplace(stem, m).second) {
      throw UserError(kExitInput, "masks '" + by_stem[stem] + "' and '" + m + "' have the same stem '" + stem +
                                      "' (use --pair order?)");
    }
  }
  std::vector<std::string> unmatched;
  for (const auto& im : images) {
    const auto it = by_stem.find(fs::path(im).stem().string());
    if (it == by_stem.end()) {
      unmatched.push_back(im);
    } else {
      pairs.emplace_back(im, it->second);
    }
  }
  if (!unmatched.empty()) {
    std::string list;
    for (std::size_t i = 0; i < unmatched.size() && i < 3; ++i) list += " '" + unmatched[i] + "'";
    if (unmatched.size() > 3) list += " ...";
    throw UserError(kExitInput, std::to_string(unmatched.size()) + " of " + std::to_string(images.size()) +
                                    " images have no mask with the same file stem:" + list + " (" +
                                    std::to_string(images.size()) + " images, " + std::to_string(masks.size()) +
                                    " masks; use --pair order to pair by position)");
  }
  return pairs;
}

}  // namespace tidewatch::cli
