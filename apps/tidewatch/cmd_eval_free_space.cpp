// `tidewatch eval-free-space INPUT...`: the UDCP pipeline's escapes judged against ground-truth open water,
// per image and in total: escape wholly in open water, escape on an obstacle, no escape although open
// water was visible, no escape where none was.
//
// INPUT: labelled photographs (a directory with images/ and masks/ as SUIM, or images with --masks,
// paired by file stem; each photograph on its own, no averaging across them), or `synthetic[:seed]`
// streams (--frames each; the renderer's free-space truth; the stable escape averaging runs as in a video).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "inputs.hpp"
#include "output_files.hpp"
#include "tidewatch/baseline/labels.hpp"
#include "tidewatch/sim/synthetic_source.hpp"
#include "tidewatch/underwater/free_space_eval.hpp"
#include "tidewatch/underwater/pipeline.hpp"

namespace tidewatch::cli {
namespace {
namespace fs = std::filesystem;
using underwater::FreeSpaceOutcome;

struct EvalOptions {
  std::vector<std::string> inputs;
  std::vector<std::string> masks;
  std::string mask_kind = "suim";
  std::string out;
  ConfigOptions config;
  int frames = 100;
  bool overwrite = false;
};

struct Totals {
  std::array<int, 4> outcome{};
  int frames = 0, visible = 0, neutral = 0;
  void add(FreeSpaceOutcome o, bool visible_water, bool was_neutral) {
    ++outcome[static_cast<int>(o)];
    ++frames;
    visible += visible_water;
    neutral += was_neutral;
  }
};

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

// The SUIM classes (other than BW) under the circle, e.g. "RI 60%, SR 12%" of the circle's pixels.
std::string classes_under(const cv::Mat& circle, const cv::Mat& suim_bgr) {
  std::array<long, 8> count{};
  long n = 0;
  for (int y = 0; y < circle.rows; ++y) {
    for (int x = 0; x < circle.cols; ++x) {
      if (!circle.at<uchar>(y, x)) continue;
      ++n;
      const cv::Vec3b p = suim_bgr.at<cv::Vec3b>(y, x);
      ++count[static_cast<std::size_t>(baseline::suim_class(p[2], p[1], p[0]))];
    }
  }
  std::string out;
  for (int c = 1; c < 8; ++c) {
    if (count[c] == 0 || n == 0) continue;
    out += (out.empty() ? "" : ", ") + std::string(baseline::suim_class_name(c)) + " " + fmt("%.0f%%", 100.0 * count[c] / n);
  }
  return out;
}

std::string outcome_text(FreeSpaceOutcome o) {
  switch (o) {
    case FreeSpaceOutcome::kEscapeInOpenWater: return "escape in open water";
    case FreeSpaceOutcome::kEscapeOnObstacle: return "**escape on an obstacle**";
    case FreeSpaceOutcome::kMissedOpenWater: return "no escape, open water visible";
    case FreeSpaceOutcome::kRefusedNoWater: return "no escape, no open water visible";
  }
  return "?";
}

std::string decision_text(const underwater::UnderwaterFrameResult& r) {
  if (!r.processed) return "neutral (" + r.failure.substr(0, r.failure.find(':')) + ")";
  return to_string(r.control.source);
}

struct Evaluation {
  underwater::UnderwaterPipeline& pipeline;
  cv::Size working;
  double radius_px;
  std::ostringstream rows;
  Totals total;
};

// Labelled photographs, each on its own: one row per image.
void evaluate_images(Evaluation& e, const std::vector<std::string>& image_args, const std::vector<std::string>& mask_args,
                     const std::string& mask_kind) {
  const auto kind = baseline::parse_mask_kind(mask_kind);
  const auto pairs = pair_files(expand_inputs(image_args, "images"), expand_inputs(mask_args, "--masks"), "stem");
  e.rows << "| image | open water (share, widest disk radius px) | decision | threshold N | outcome | circle covers |\n"
         << "|---|---|---|---|---|---|\n";
  for (const auto& [im, mk] : pairs) {
    const cv::Mat bgr = cv::imread(im, cv::IMREAD_COLOR);
    const cv::Mat raw = cv::imread(mk, kind == baseline::MaskKind::kSuim ? cv::IMREAD_COLOR : cv::IMREAD_GRAYSCALE);
    if (bgr.empty()) throw UserError(kExitInput, im + ": cannot read image");
    if (raw.empty()) throw UserError(kExitInput, mk + ": cannot read mask");
    e.pipeline.reset();  // photographs, not a stream
    const auto r = e.pipeline.process(bgr);
    const auto truth = underwater::make_free_space_truth(baseline::free_mask_from(raw, kind), e.working, e.radius_px);
    const auto j = underwater::judge_free_space(r.valid_escape(), r.control.escape_px, e.radius_px, truth);
    e.total.add(j.outcome, truth.visible, r.control.source == EscapeSource::kNeutral);
    std::string covers;
    if (j.outcome == FreeSpaceOutcome::kEscapeOnObstacle) {
      if (kind == baseline::MaskKind::kSuim) {
        cv::Mat classes;
        cv::resize(raw, classes, e.working, 0, 0, cv::INTER_NEAREST);
        covers = classes_under(j.circle, classes);
      } else {
        covers = fmt("%.0f%% obstacle", 100.0 * (1.0 - j.circle_open_share));
      }
    }
    e.rows << "| " << fs::path(im).stem().string() << " | " << fmt("%.0f%%", 100 * truth.open_share) << ", "
           << fmt("%.0f", truth.largest_open_disk_px) << (truth.visible ? "" : " (not visible)") << " | " << decision_text(r)
           << " | " << (r.processed ? fmt("%.3f", r.segmentation.threshold_N) : "-") << " | " << outcome_text(j.outcome)
           << " | " << covers << " |\n";
  }
}

// Synthetic streams (the stable escape averaging runs as in a video): one row per stream.
void evaluate_streams(Evaluation& e, const std::vector<int>& seeds, int frames) {
  for (int seed : seeds) {
    if (seed == seeds.front()) {
      if (e.rows.tellp() > 0) e.rows << "\n";
      e.rows << "| stream | frames | open water visible | escape in open water | escape on an obstacle | no escape, water visible | no escape, none visible |\n"
             << "|---|---|---|---|---|---|---|\n";
    }
    sim::UnderwaterSimConfig sc;
    sc.seed = seed;
    sc.frames = frames;
    sim::SyntheticFrameSource src(sc);
    e.pipeline.reset();
    Totals stream;
    io::Frame f;
    while (src.read(f)) {
      const auto r = e.pipeline.process(f.bgr, f.index, f.time_s);
      const auto truth = underwater::make_free_space_truth(src.truth().free_mask, e.working, e.radius_px);
      const auto j = underwater::judge_free_space(r.valid_escape(), r.control.escape_px, e.radius_px, truth);
      const bool neutral = r.control.source == EscapeSource::kNeutral;
      stream.add(j.outcome, truth.visible, neutral);
      e.total.add(j.outcome, truth.visible, neutral);
    }
    e.rows << "| synthetic:" << seed << " | " << stream.frames << " | " << stream.visible << " | " << stream.outcome[0] << " | "
           << stream.outcome[1] << " | " << stream.outcome[2] << " | " << stream.outcome[3] << " |\n";
  }
}

int run_eval_free_space(const EvalOptions& o) {
  const auto config = load_config<underwater::UnderwaterConfig>(o.config);
  std::unique_ptr<underwater::UnderwaterPipeline> pipeline;
  try {
    pipeline = std::make_unique<underwater::UnderwaterPipeline>(config);
  } catch (const ConfigError& e) {
    throw UserError(kExitConfig, e.what());
  }
  if (!o.out.empty()) prepare_output_dir(o.out, o.overwrite);
  const cv::Size working(config.frame.width_px, config.frame.height_px);
  Evaluation e{*pipeline, working, underwater::scaled_sizes(config, working.width).radius_px, {}, {}};
  std::vector<std::string> image_args, mask_args = o.masks;
  std::vector<int> seeds;
  for (const auto& in : o.inputs) {
    int seed = 0;
    if (sim::parse_synthetic_spec(in, seed)) {
      seeds.push_back(seed);
    } else if (o.masks.empty() && fs::is_directory(fs::path(in) / "images") && fs::is_directory(fs::path(in) / "masks")) {
      image_args.push_back((fs::path(in) / "images").string());
      mask_args.push_back((fs::path(in) / "masks").string());
    } else {
      image_args.push_back(in);
    }
  }
  if (!image_args.empty()) {
    if (mask_args.empty()) throw UserError(kExitUsage, "eval-free-space: images need --masks (or a directory with images/ and masks/)");
    evaluate_images(e, image_args, mask_args, o.mask_kind);
  }
  evaluate_streams(e, seeds, o.frames);
  const Totals& total = e.total;
  if (total.frames == 0) throw UserError(kExitInput, "eval-free-space: no frames");
  std::ostringstream md;
  md << "## tidewatch eval-free-space" << (o.config.preset.empty() ? "" : " (preset " + o.config.preset + ")") << "\n\n"
     << "An escape is in open water when every pixel of its safety circle (r = " << fmt("%.1f", e.radius_px) << " px at "
     << working.width << "x" << working.height << ") is open water; open water is visible when it holds such a circle.\n\n"
     << e.rows.str() << "\n"
     << "| total | frames | open water visible | escape in open water | escape on an obstacle | no escape, water visible | no escape, none visible | neutral (untrusted) |\n"
     << "|---|---|---|---|---|---|---|---|\n"
     << "| all | " << total.frames << " | " << total.visible << " | " << total.outcome[0] << " | " << total.outcome[1] << " | "
     << total.outcome[2] << " | " << total.outcome[3] << " | " << total.neutral << " |\n";
  std::cout << md.str();
  if (!o.out.empty()) {
    write_file_atomic((fs::path(o.out) / "eval_free_space.md").string(), md.str());
  }
  return kExitOk;
}

const bool kRegistered = register_command([](CLI::App& app) {
  auto* sub = app.add_subcommand("eval-free-space",
                                 "UDCP escapes against ground-truth open water: in open water, on an obstacle, missed, refused");
  auto o = std::make_shared<EvalOptions>();
  sub->add_option("input", o->inputs,
                  "images (files, directories, globs) with --masks, a directory with images/ and masks/ (SUIM), or synthetic[:seed]")
      ->required();
  sub->add_option("--masks", o->masks, "ground-truth masks (files, directories or globs), paired with the images by file stem");
  sub->add_option("--mask-kind", o->mask_kind, "suim (colour classes, BW = open water) or binary (255 = open water)")
      ->check(CLI::IsMember({"suim", "binary"}));
  sub->add_option("--frames", o->frames, "frames per synthetic stream")->check(CLI::PositiveNumber);
  sub->add_option("-o,--out", o->out, "also write OUT/eval_free_space.md");
  o->config.add_to(*sub);
  sub->add_flag("--overwrite", o->overwrite, "replace a non-empty output directory");
  return [o]() { return run_eval_free_space(*o); };
});

}  // namespace
}  // namespace tidewatch::cli
