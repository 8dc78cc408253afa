// `tidewatch baseline train IMAGES... --masks MASKS... -o model.yml`: trains the superpixel baseline's
// water colour model ([12] of paper 000) from labelled images; registers the "baseline" config for
// `tidewatch config --dump`.
#include <glob.h>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

#include "cli.hpp"
#include "tidewatch/baseline/config.hpp"
#include "tidewatch/baseline/labels.hpp"
#include "tidewatch/baseline/training.hpp"
#include "tidewatch/baseline/water_model.hpp"

namespace tidewatch::cli {
namespace {

namespace fs = std::filesystem;

const bool kConfigRegistered =
    register_config("baseline", [](const std::string& file, const std::vector<std::string>& sets) {
      baseline::SuperpixelConfig config;
      ParamList list = describe(config);
      ConfigOptions{file, sets}.apply(list);
      config.validate();
      return list.dump_yaml();
    });

bool is_image_file(const fs::path& p) {
  static const std::set<std::string> kExt = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".pgm"};
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return kExt.count(ext) > 0;
}

// Files, directories (their image files, not recursive) and glob patterns -> sorted-per-argument file list.
std::vector<std::string> expand_inputs(const std::vector<std::string>& args, const std::string& what) {
  std::vector<std::string> out;
  for (const auto& arg : args) {
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      std::vector<std::string> files;
      for (const auto& entry : fs::directory_iterator(arg, ec)) {
        if (entry.is_regular_file() && is_image_file(entry.path())) files.push_back(entry.path().string());
      }
      if (files.empty()) throw UserError(kExitInput, what + ": directory '" + arg + "' holds no image files");
      std::sort(files.begin(), files.end());
      out.insert(out.end(), files.begin(), files.end());
    } else if (fs::exists(arg, ec)) {
      out.push_back(arg);
    } else if (arg.find_first_of("*?[") != std::string::npos) {
      glob_t g{};
      const int rc = glob(arg.c_str(), 0, nullptr, &g);
      std::vector<std::string> files;
      if (rc == 0) {
        for (std::size_t i = 0; i < g.gl_pathc; ++i) {
          if (fs::is_regular_file(g.gl_pathv[i], ec)) files.emplace_back(g.gl_pathv[i]);
        }
      }
      globfree(&g);
      if (files.empty()) throw UserError(kExitInput, what + ": pattern '" + arg + "' matches no file");
      std::sort(files.begin(), files.end());
      out.insert(out.end(), files.begin(), files.end());
    } else {
      throw UserError(kExitInput, what + ": '" + arg + "' does not exist");
    }
  }
  return out;
}

// Image -> mask pairs, by file stem (default) or by position in the sorted lists.
std::vector<std::pair<std::string, std::string>> pair_files(const std::vector<std::string>& images,
                                                            const std::vector<std::string>& masks,
                                                            const std::string& mode) {
  std::vector<std::pair<std::string, std::string>> pairs;
  if (mode == "order") {
    if (images.size() != masks.size()) {
      throw UserError(kExitInput, "baseline train: " + std::to_string(images.size()) + " images but " +
                                      std::to_string(masks.size()) + " masks (--pair order needs equal counts)");
    }
    for (std::size_t i = 0; i < images.size(); ++i) pairs.emplace_back(images[i], masks[i]);
    return pairs;
  }
  std::map<std::string, std::string> by_stem;
  for (const auto& m : masks) {
    const std::string stem = fs::path(m).stem().string();
    if (!by_stem.emplace(stem, m).second) {
      throw UserError(kExitInput, "baseline train: masks '" + by_stem[stem] + "' and '" + m +
                                      "' have the same stem '" + stem + "' (use --pair order?)");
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
    throw UserError(kExitInput, "baseline train: " + std::to_string(unmatched.size()) + " of " +
                                    std::to_string(images.size()) + " images have no mask with the same file stem:" +
                                    list + " (" + std::to_string(images.size()) + " images, " +
                                    std::to_string(masks.size()) + " masks; use --pair order to pair by position)");
  }
  return pairs;
}

// True if every pixel of a colour mask is SUIM class BW (000) or SR (111): a binary mask, most likely.
bool suim_only_bw_and_sr(const cv::Mat& bgr) {
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const int c = baseline::suim_class(row[x][2], row[x][1], row[x][0]);
      if (c != 0 && c != 7) return false;
    }
  }
  return true;
}

const bool kRegistered = register_command([](CLI::App& app) {
  auto* group = app.add_subcommand("baseline", "the superpixel baseline of paper 000 ([12], Rodriguez-Teiles et al.)");
  group->require_subcommand(1);
  auto* train = group->add_subcommand("train", "learn the water colour model from images and free-space masks");
  struct Opts {
    std::vector<std::string> images;
    std::vector<std::string> masks;
    std::string mask_kind = "suim";
    std::string pair = "stem";
    std::string output;
    bool overwrite = false;
    ConfigOptions config;
  };
  auto opts = std::make_shared<Opts>();
  train->add_option("images", opts->images, "training images: files, directories or glob patterns")->required();
  train->add_option("--masks", opts->masks, "masks: files, directories or glob patterns")->required();
  train->add_option("--mask-kind", opts->mask_kind, "suim (BW class = free) or binary (255 = free)")
      ->check(CLI::IsMember({"suim", "binary"}));
  train->add_option("--pair", opts->pair, "pair images with masks by file stem or by sorted order")
      ->check(CLI::IsMember({"stem", "order"}));
  train->add_option("-o,--output", opts->output, "model file to write (YAML)")->required();
  train->add_flag("--overwrite", opts->overwrite, "replace an existing model file");
  opts->config.add_to(*train);

  return [opts, train]() -> int {
    if (!train->parsed()) throw UserError(kExitUsage, "baseline: expected a subcommand (train)");
    auto config = load_config<baseline::SuperpixelConfig>(opts->config);
    try {
      config.validate();
    } catch (const ConfigError& e) {
      throw UserError(kExitConfig, e.what());
    }
    std::error_code ec;
    if (fs::exists(opts->output, ec) && !opts->overwrite) {
      throw UserError(kExitOutput, opts->output + ": exists (pass --overwrite to replace it)");
    }
    const fs::path parent = fs::path(opts->output).parent_path();
    if (!parent.empty() && !fs::is_directory(parent, ec)) {
      throw UserError(kExitOutput, opts->output + ": directory '" + parent.string() + "' does not exist");
    }
    const auto kind = baseline::parse_mask_kind(opts->mask_kind);
    const auto images = expand_inputs(opts->images, "images");
    const auto masks = expand_inputs(opts->masks, "--masks");
    const auto pairs = pair_files(images, masks, opts->pair);

    std::vector<baseline::TrainingSample> samples;
    bool only_black_and_white = kind == baseline::MaskKind::kSuim;
    for (const auto& [image_path, mask_path] : pairs) {
      baseline::TrainingSample s;
      s.name = image_path;
      s.bgr = cv::imread(image_path, cv::IMREAD_COLOR);
      if (s.bgr.empty()) throw UserError(kExitInput, "cannot read image '" + image_path + "'");
      const cv::Mat raw = cv::imread(mask_path, kind == baseline::MaskKind::kSuim ? cv::IMREAD_COLOR : cv::IMREAD_GRAYSCALE);
      if (raw.empty()) throw UserError(kExitInput, "cannot read mask '" + mask_path + "'");
      if (raw.size() != s.bgr.size()) {
        const double ai = static_cast<double>(s.bgr.cols) / s.bgr.rows;
        const double am = static_cast<double>(raw.cols) / raw.rows;
        if (std::abs(ai - am) > 0.02 * ai) {
          throw UserError(kExitInput, "image '" + image_path + "' is " + std::to_string(s.bgr.cols) + "x" +
                                          std::to_string(s.bgr.rows) + " but mask '" + mask_path + "' is " +
                                          std::to_string(raw.cols) + "x" + std::to_string(raw.rows) +
                                          " (expected the same size or aspect ratio)");
        }
      }
      s.free_mask = baseline::free_mask_from(raw, kind);
      if (only_black_and_white) only_black_and_white = suim_only_bw_and_sr(raw);
      samples.push_back(std::move(s));
    }

    if (only_black_and_white) {
      std::fprintf(stderr,
                   "tidewatch: warning: the masks hold only black and white; as SUIM masks, black is water (BW) and "
                   "white sea floor (SR). If 255 means free, pass --mask-kind binary.\n");
    }
    baseline::TrainingResult result;
    try {
      result = baseline::train_water_model(samples, config);
    } catch (const std::invalid_argument& e) {
      throw UserError(kExitInput, e.what());
    }
    try {
      baseline::save_model(result.model, opts->output);
    } catch (const baseline::ModelError& e) {
      throw UserError(kExitOutput, e.what());
    }
    const auto& t = result.model.training;
    std::printf("trained on %d images (%s masks, paired by %s): %d free, %d obstacle, %d mixed superpixels\n",
                t.images, opts->mask_kind.c_str(), opts->pair.c_str(), t.free_examples, t.obstacle_examples,
                t.ignored_examples);
    std::printf("%zu water prototypes, SSD threshold %.3f; on the training superpixels: free %.3f, obstacle %.3f, "
                "balanced accuracy %.3f\n",
                result.model.prototypes.size(), result.model.ssd_threshold, t.true_free_rate, t.true_obstacle_rate,
                t.balanced_accuracy);
    std::printf("wrote %s\n", opts->output.c_str());
    return kExitOk;
  };
});

}  // namespace
}  // namespace tidewatch::cli
