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
#include "inputs.hpp"
#include "interrupt.hpp"
#include "output_files.hpp"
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

struct TrainOptions {
  LabelledInputs in;
  std::string output;
  bool overwrite = false;
};

struct EvalOptions {
  LabelledInputs in;
  std::string model;
  std::string draw;
  bool overwrite = false;
};

int run_train(const TrainOptions& o) {
  const auto config = load_baseline_config(o.in.config);
  check_output_file(o.output, o.overwrite);
  const auto samples = load_labelled(o.in);
  baseline::TrainingResult result;
  try {
    result = baseline::train_water_model(samples, config);
  } catch (const std::invalid_argument& e) {
    throw UserError(kExitInput, e.what());
  }
  try {
    write_file_atomic(o.output, baseline::model_to_yaml(result.model));
  } catch (const baseline::ModelError& e) {
    throw UserError(kExitOutput, o.output + ": " + e.what());
  } catch (const cv::Exception& e) {
    throw UserError(kExitOutput, o.output + ": cannot write: " + e.err);
  }
  const auto& t = result.model.training;
  std::printf("trained on %d images (%s masks, paired by %s): %d free, %d obstacle, %d mixed superpixels\n", t.images,
              o.in.mask_kind.c_str(), o.in.pair.c_str(), t.free_examples, t.obstacle_examples, t.ignored_examples);
  std::printf("%zu water prototypes, SSD threshold %.3f; on the training superpixels: free %.3f, obstacle %.3f, "
              "balanced accuracy %.3f\n",
              result.model.prototypes.size(), result.model.ssd_threshold, t.true_free_rate, t.true_obstacle_rate,
              t.balanced_accuracy);
  std::printf("wrote %s\n", o.output.c_str());
  return kExitOk;
}

// Sums of the per-image scores of `baseline eval`.
struct EvalTotals {
  int images = 0, safe = 0, none = 0;
  double balanced_accuracy = 0.0, sum_ms = 0.0, sum_ms2 = 0.0;

  void add(const baseline::FrameScore& score, double ms) {
    ++images;
    safe += score.safe_escape ? 1 : 0;
    none += score.escape_found ? 0 : 1;
    balanced_accuracy += score.balanced_accuracy;
    sum_ms += ms;
    sum_ms2 += ms * ms;
  }
  void print(std::size_t of, bool interrupted) const {
    const double n = static_cast<double>(images);
    const double mean = n > 0 ? sum_ms / n : 0.0;
    const double sd = n > 0 ? std::sqrt(std::max(0.0, sum_ms2 / n - mean * mean)) : 0.0;
    const std::string note =
        interrupted ? " (interrupted after " + std::to_string(images) + " of " + std::to_string(of) + " images)" : "";
    std::printf("\n%d images: safe escape %d/%d (%.0f %%), no escape %d/%d, mean pixel balanced accuracy %.3f, "
                "%.1f +- %.1f ms per frame%s\n",
                images, safe, images, n > 0 ? 100.0 * safe / n : 0.0, none, images, n > 0 ? balanced_accuracy / n : 0.0,
                mean, sd, note.c_str());
  }
};

int run_eval(const EvalOptions& o) {
  const auto config = load_baseline_config(o.in.config);
  baseline::WaterModel model;
  try {
    model = baseline::load_model(o.model);
  } catch (const baseline::ModelError& e) {
    throw UserError(kExitInput, e.what());
  }
  const auto samples = load_labelled(o.in);
  if (!o.draw.empty()) prepare_output_dir(o.draw, o.overwrite);
  install_interrupt_handlers();
  const baseline::SuperpixelDetector detector(config, model);
  std::printf("| image | truth free %% | said free %% | pixel balanced accuracy | escape | safe | ms |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  EvalTotals totals;
  for (const auto& s : samples) {
    if (interrupt_requested()) break;
    const baseline::SuperpixelFrameResult r = detector.process(s.bgr);
    const baseline::FrameScore score = baseline::score_frame(r.frame, s.free_mask);
    const double ms = r.frame.total_ms();
    std::printf("| %s | %.1f | %.1f | %.3f | %s | %s | %.1f |\n", fs::path(s.name).filename().string().c_str(),
                100.0 * score.free_share_truth, 100.0 * score.free_share_said, score.balanced_accuracy,
                score.escape_found ? "found" : "upward", score.safe_escape ? "yes" : "no", ms);
    std::fflush(stdout);
    totals.add(score, ms);
    if (!o.draw.empty()) {
      const fs::path out = fs::path(o.draw) / (fs::path(s.name).stem().string() + ".png");
      write_image_atomic(out.string(), baseline::draw_superpixel_result(s.bgr, r));
    }
  }
  totals.print(samples.size(), interrupt_requested());
  return interrupt_requested() ? interrupted_exit_code() : kExitOk;
}

const bool kRegistered = register_command([](CLI::App& app) {
  auto* group = app.add_subcommand("baseline", "the superpixel baseline of paper 000 ([12], Rodriguez-Teiles et al.)");
  group->require_subcommand(1);
  auto train_options = std::make_shared<TrainOptions>();
  auto* train = group->add_subcommand("train", "learn the water colour model from images and free-space masks");
  train_options->in.add_to(*train, "training");
  train->add_option("-o,--output", train_options->output, "model file to write (YAML)")->required();
  train->add_flag("--overwrite", train_options->overwrite, "replace an existing model file");
  auto eval_options = std::make_shared<EvalOptions>();
  auto* eval = group->add_subcommand("eval", "run a model on labelled images: safe-escape share, accuracy, time");
  eval_options->in.add_to(*eval, "test");
  eval->add_option("-m,--model", eval_options->model, "model file from `tidewatch baseline train`")->required();
  eval->add_option("--draw", eval_options->draw, "write a picture per image (superpixels, classes, escape) to this directory");
  eval->add_flag("--overwrite", eval_options->overwrite, "allow a non-empty --draw directory");

  return [train_options, eval_options, train, eval]() -> int {
    if (train->parsed()) return run_train(*train_options);
    if (eval->parsed()) return run_eval(*eval_options);
    throw UserError(kExitUsage, "baseline: expected a subcommand (train or eval)");
  };
});

}  // namespace
}  // namespace tidewatch::cli
