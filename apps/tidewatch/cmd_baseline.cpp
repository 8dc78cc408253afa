// `tidewatch baseline train IMAGES... --masks MASKS... -o model.yml`: trains the superpixel baseline's
// water colour model ([12] of paper 000) from labelled images.
// `tidewatch baseline eval IMAGES... --masks MASKS... --model model.yml`: runs it on labelled images and
// prints, as markdown, the safe-escape share, the no-escape share, the pixel balanced accuracy and the time.
// Registers the "baseline" config for `tidewatch config --dump`.
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

#include "cli.hpp"
#include "output_files.hpp"
#include "inputs.hpp"
#include "tidewatch/baseline/config.hpp"
#include "tidewatch/baseline/detector.hpp"
#include "tidewatch/baseline/draw.hpp"
#include "tidewatch/baseline/scoring.hpp"
#include "tidewatch/baseline/labels.hpp"
#include "tidewatch/baseline/training.hpp"
#include "tidewatch/baseline/water_model.hpp"

namespace tidewatch::cli {
namespace {

namespace fs = std::filesystem;

const bool kConfigRegistered =
    register_config_of<baseline::SuperpixelConfig>("baseline", "the superpixel baseline of paper 000 ([12], `tidewatch avoid --method superpixel`)");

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

// Options both subcommands share: the labelled images.
struct LabelledInputs {
  std::vector<std::string> images;
  std::vector<std::string> masks;
  std::string mask_kind = "suim";
  std::string pair = "stem";
  ConfigOptions config;

  void add_to(CLI::App& sub, const char* what) {
    sub.add_option("images", images, std::string(what) + " images: files, directories or glob patterns")->required();
    sub.add_option("--masks", masks, "masks: files, directories or glob patterns")->required();
    sub.add_option("--mask-kind", mask_kind, "suim (BW class = free) or binary (255 = free)")
        ->check(CLI::IsMember({"suim", "binary"}));
    sub.add_option("--pair", pair, "pair images with masks by file stem or by sorted order")
        ->check(CLI::IsMember({"stem", "order"}));
    config.add_to(sub);
  }
};

baseline::SuperpixelConfig load_baseline_config(const ConfigOptions& options) {
  auto config = load_config<baseline::SuperpixelConfig>(options);
  try {
    config.validate();
  } catch (const ConfigError& e) {
    throw UserError(kExitConfig, e.what());
  }
  return config;
}

// Reads every pair; warns when SUIM-kind masks hold only black and white.
std::vector<baseline::TrainingSample> load_labelled(const LabelledInputs& in) {
  const auto kind = baseline::parse_mask_kind(in.mask_kind);
  const auto images = expand_inputs(in.images, "images");
  const auto masks = expand_inputs(in.masks, "--masks");
  const auto pairs = pair_files(images, masks, in.pair);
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
  return samples;
}

void check_output_file(const std::string& path, bool overwrite) {
  std::error_code ec;
  if (fs::exists(path, ec) && !overwrite) throw UserError(kExitOutput, path + ": exists (pass --overwrite to replace it)");
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    throw UserError(kExitOutput, path + ": directory '" + parent.string() + "' does not exist");
  }
}

int run_train(const LabelledInputs& in, const std::string& output, bool overwrite) {
  const auto config = load_baseline_config(in.config);
  check_output_file(output, overwrite);
  const auto samples = load_labelled(in);
  baseline::TrainingResult result;
  try {
    result = baseline::train_water_model(samples, config);
  } catch (const std::invalid_argument& e) {
    throw UserError(kExitInput, e.what());
  }
  try {
    baseline::save_model(result.model, output);
  } catch (const baseline::ModelError& e) {
    throw UserError(kExitOutput, e.what());
  }
  const auto& t = result.model.training;
  std::printf("trained on %d images (%s masks, paired by %s): %d free, %d obstacle, %d mixed superpixels\n", t.images,
              in.mask_kind.c_str(), in.pair.c_str(), t.free_examples, t.obstacle_examples, t.ignored_examples);
  std::printf("%zu water prototypes, SSD threshold %.3f; on the training superpixels: free %.3f, obstacle %.3f, "
              "balanced accuracy %.3f\n",
              result.model.prototypes.size(), result.model.ssd_threshold, t.true_free_rate, t.true_obstacle_rate,
              t.balanced_accuracy);
  std::printf("wrote %s\n", output.c_str());
  return kExitOk;
}

int run_eval(const LabelledInputs& in, const std::string& model_path, const std::string& draw_dir, bool overwrite) {
  const auto config = load_baseline_config(in.config);
  baseline::WaterModel model;
  try {
    model = baseline::load_model(model_path);
  } catch (const baseline::ModelError& e) {
    throw UserError(kExitInput, e.what());
  }
  const auto samples = load_labelled(in);
  if (!draw_dir.empty()) prepare_output_dir(draw_dir, overwrite);
  const baseline::SuperpixelDetector detector(config, model);
  std::printf("| image | truth free %% | said free %% | pixel balanced accuracy | escape | safe | ms |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  int safe = 0, none = 0;
  double ba = 0.0, sum_ms = 0.0, sum_ms2 = 0.0;
  for (const auto& s : samples) {
    const baseline::SuperpixelFrameResult r = detector.process(s.bgr);
    const baseline::FrameScore score = baseline::score_frame(r.frame, s.free_mask);
    const double ms = r.frame.total_ms();
    std::printf("| %s | %.1f | %.1f | %.3f | %s | %s | %.1f |\n", fs::path(s.name).filename().string().c_str(),
                100.0 * score.free_share_truth, 100.0 * score.free_share_said, score.balanced_accuracy,
                score.escape_found ? "found" : "upward", score.safe_escape ? "yes" : "no", ms);
    safe += score.safe_escape ? 1 : 0;
    none += score.escape_found ? 0 : 1;
    ba += score.balanced_accuracy;
    sum_ms += ms;
    sum_ms2 += ms * ms;
    if (!draw_dir.empty()) {
      const fs::path out = fs::path(draw_dir) / (fs::path(s.name).stem().string() + ".png");
      if (!cv::imwrite(out.string(), baseline::draw_superpixel_result(s.bgr, r))) {
        throw UserError(kExitOutput, out.string() + ": cannot write");
      }
    }
  }
  const double n = static_cast<double>(samples.size());
  const double mean = sum_ms / n;
  const double sd = std::sqrt(std::max(0.0, sum_ms2 / n - mean * mean));
  std::printf("\n%zu images: safe escape %d/%zu (%.0f %%), no escape %d/%zu, mean pixel balanced accuracy %.3f, "
              "%.1f +- %.1f ms per frame\n",
              samples.size(), safe, samples.size(), 100.0 * safe / n, none, samples.size(), ba / n, mean, sd);
  return kExitOk;
}

const bool kRegistered = register_command([](CLI::App& app) {
  auto* group = app.add_subcommand("baseline", "the superpixel baseline of paper 000 ([12], Rodriguez-Teiles et al.)");
  group->require_subcommand(1);
  struct Opts {
    LabelledInputs train_in;
    std::string output;
    bool train_overwrite = false;
    LabelledInputs eval_in;
    std::string model;
    std::string draw;
    bool eval_overwrite = false;
  };
  auto opts = std::make_shared<Opts>();
  auto* train = group->add_subcommand("train", "learn the water colour model from images and free-space masks");
  opts->train_in.add_to(*train, "training");
  train->add_option("-o,--output", opts->output, "model file to write (YAML)")->required();
  train->add_flag("--overwrite", opts->train_overwrite, "replace an existing model file");
  auto* eval = group->add_subcommand("eval", "run a model on labelled images: safe-escape share, accuracy, time");
  opts->eval_in.add_to(*eval, "test");
  eval->add_option("-m,--model", opts->model, "model file from `tidewatch baseline train`")->required();
  eval->add_option("--draw", opts->draw, "write a picture per image (superpixels, classes, escape) to this directory");
  eval->add_flag("--overwrite", opts->eval_overwrite, "allow a non-empty --draw directory");

  return [opts, train, eval]() -> int {
    if (train->parsed()) return run_train(opts->train_in, opts->output, opts->train_overwrite);
    if (eval->parsed()) return run_eval(opts->eval_in, opts->model, opts->draw, opts->eval_overwrite);
    throw UserError(kExitUsage, "baseline: expected a subcommand (train or eval)");
  };
});

}  // namespace
}  // namespace tidewatch::cli
