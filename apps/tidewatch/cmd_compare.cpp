// `tidewatch compare INPUT`: the UDCP method of paper 000 against the superpixel baseline [12] on the same
// frames -- Tables I/II (time per frame on one core, mean and std, ratio), the safe-escape share where
// ground truth exists, and a side-by-side video.
//
// Ground truth: `synthetic[:seed]` (the renderer's free-space truth) or labelled images (a directory with
// images/ and masks/ as SUIM, or INPUT with --masks). Without --model the baseline is trained on the first
// half of the labelled frames and both methods are tested on the second half.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numeric>
#include <sstream>

#include "cli.hpp"
#include "inputs.hpp"
#include "methods.hpp"
#include "output_files.hpp"
#include "tidewatch/baseline/labels.hpp"
#include "tidewatch/baseline/scoring.hpp"
#include "tidewatch/baseline/training.hpp"
#include "tidewatch/sim/synthetic_source.hpp"

namespace tidewatch::cli {
namespace {
namespace fs = std::filesystem;

struct CompareOptions {
  std::string input;
  std::vector<std::string> masks;
  std::string mask_kind = "suim";
  std::string model;
  std::string baseline_config;
  std::string out = "out/compare";
  ConfigOptions config;
  int frames = 120;
  bool overwrite = false;
  bool no_video = false;
};

struct Labelled {
  cv::Mat bgr;
  cv::Mat truth;  // CV_8U, 255 = free; empty without ground truth
  int index = 0;
  double time_s = 0;
  std::string name;
};

struct Stats {
  std::vector<double> ms;
  int frames = 0, scored = 0, safe = 0, no_escape = 0;
  double balanced_accuracy = 0;
  double mean() const { return ms.empty() ? 0 : std::accumulate(ms.begin(), ms.end(), 0.0) / ms.size(); }
  double stddev() const {
    if (ms.size() < 2) return 0;
    const double m = mean();
    double s = 0;
    for (double v : ms) s += (v - m) * (v - m);
    return std::sqrt(s / (ms.size() - 1));
  }
};

std::vector<Labelled> load_frames(const CompareOptions& o, bool& independent, std::string& what) {
  std::vector<Labelled> frames;
  int seed = 1;
  if (sim::parse_synthetic_spec(o.input, seed)) {
    sim::UnderwaterSimConfig sc;
    sc.seed = seed;
    sc.frames = o.frames;
    sim::SyntheticFrameSource src(sc);
    io::Frame f;
    while (src.read(f)) frames.push_back({f.bgr.clone(), src.truth().free_mask.clone(), f.index, f.time_s, ""});
    independent = false;
    what = "synthetic stream (seed " + std::to_string(seed) + ", " + std::to_string(frames.size()) + " frames, free-space truth of the renderer)";
    return frames;
  }
  std::vector<std::string> image_args{o.input}, mask_args = o.masks;
  if (fs::is_directory(fs::path(o.input) / "images") && fs::is_directory(fs::path(o.input) / "masks") && o.masks.empty()) {
    image_args = {(fs::path(o.input) / "images").string()};
    mask_args = {(fs::path(o.input) / "masks").string()};
  }
  if (!mask_args.empty()) {
    const auto kind = baseline::parse_mask_kind(o.mask_kind);
    const auto pairs = pair_files(expand_inputs(image_args, "images"), expand_inputs(mask_args, "--masks"), "stem");
    int i = 0;
    for (const auto& [im, mk] : pairs) {
      Labelled l;
      l.bgr = cv::imread(im, cv::IMREAD_COLOR);
      const cv::Mat raw = cv::imread(mk, kind == baseline::MaskKind::kSuim ? cv::IMREAD_COLOR : cv::IMREAD_GRAYSCALE);
      if (l.bgr.empty()) throw UserError(kExitInput, im + ": cannot read image");
      if (raw.empty()) throw UserError(kExitInput, mk + ": cannot read mask");
      l.truth = baseline::free_mask_from(raw, kind);
      l.index = i++;
      l.name = fs::path(im).stem().string();
      frames.push_back(l);
    }
    independent = true;  // photographs, not a stream
    what = std::to_string(frames.size()) + " labelled images (" + o.mask_kind + " masks)";
    return frames;
  }
  auto src = open_input(o.input, o.frames);
  io::Frame f;
  while ((o.frames <= 0 || static_cast<int>(frames.size()) < o.frames) && src->read(f)) {
    frames.push_back({f.bgr.clone(), cv::Mat(), f.index, f.time_s, f.stem});
  }
  independent = src->is_image_set();
  what = src->name() + " (" + std::to_string(frames.size()) + " frames, no ground truth)";
  return frames;
}

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

int run_compare(const CompareOptions& o) {
  const auto config = load_config<underwater::UnderwaterConfig>(o.config);
  baseline::SuperpixelConfig sp;
  {
    ParamList list = describe(sp);
    ConfigOptions{o.baseline_config, {}}.apply(list);
  }
  bool independent = false;
  std::string what;
  auto frames = load_frames(o, independent, what);
  if (frames.empty()) throw UserError(kExitInput, o.input + ": no frames");
  prepare_output_dir(o.out, o.overwrite);

  // Training: a given model, or the first half of the labelled frames (the test set is the second half).
  std::size_t test_begin = 0;
  baseline::WaterModel model;
  std::string training_note;
  if (!o.model.empty()) {
    try {
      model = baseline::load_model(o.model);
    } catch (const baseline::ModelError& e) {
      throw UserError(kExitInput, e.what());
    }
    training_note = "baseline model " + o.model + "; all frames tested";
  } else {
    if (frames.front().truth.empty()) throw UserError(kExitUsage, "compare: no ground truth to train the baseline on; pass --model FILE");
    if (frames.size() < 2) throw UserError(kExitInput, "compare: need at least 2 labelled frames (train on half, test on half)");
    test_begin = frames.size() / 2;
    std::vector<baseline::TrainingSample> samples;
    for (std::size_t i = 0; i < test_begin; ++i) samples.push_back({frames[i].bgr, frames[i].truth, std::to_string(frames[i].index)});
    try {
      model = baseline::train_water_model(samples, sp).model;
    } catch (const std::exception& e) {
      throw UserError(kExitInput, std::string("compare: training the baseline failed: ") + e.what());
    }
    training_note = "baseline trained on frames 0-" + std::to_string(test_begin - 1) + " (first half), both methods tested on frames " +
                    std::to_string(test_begin) + "-" + std::to_string(frames.size() - 1) + " (second half)";
  }

  // Both methods on the same frames, one core, alternating per frame so load changes hit both alike.
  cv::setNumThreads(1);
  auto udcp = make_udcp_method(config);
  auto superpixel = make_superpixel_method(sp, model, config);
  // Warm-up on the first test frame (buffers, lazy initialisation), not timed.
  udcp->process(frames[test_begin].bgr, 0, 0.0, false);
  superpixel->process(frames[test_begin].bgr, 0, 0.0, false);
  udcp->reset();
  superpixel->reset();
  Stats su, ss;
  PartialVideo video((fs::path(o.out) / "compare.mp4").string(), 15.0);
  for (std::size_t i = test_begin; i < frames.size(); ++i) {
    const Labelled& f = frames[i];
    if (independent) {
      udcp->reset();
      superpixel->reset();
    }
    const auto a = udcp->process(f.bgr, f.index, f.time_s, !o.no_video);
    const auto b = superpixel->process(f.bgr, f.index, f.time_s, !o.no_video);
    for (auto [r, s] : {std::pair{&a, &su}, std::pair{&b, &ss}}) {
      ++s->frames;
      s->ms.push_back(r->total_ms);
      s->no_escape += r->control.source != underwater::EscapeSource::kRoi;
      if (!f.truth.empty() && r->processed) {
        const auto score = baseline::score_frame(r->frame, f.truth);
        ++s->scored;
        s->safe += score.safe_escape;
        s->balanced_accuracy += score.balanced_accuracy;
      }
    }
    if (!o.no_video) {
      cv::Mat right = b.view;
      if (right.rows != a.view.rows) cv::resize(right, right, cv::Size(right.cols * a.view.rows / right.rows, a.view.rows));
      cv::Mat side;
      cv::hconcat(a.view, right, side);
      video.write(side);
    }
  }
  video.commit();
  cv::setNumThreads(-1);

  std::ostringstream md;
  md << "## tidewatch compare: " << what << "\n\n" << training_note << ". Per-frame time on one core (cv::setNumThreads(1)), both methods in the same run, after one untimed warm-up frame.\n\n";
  md << "| method | average time (s) | std. deviation (s) | frames |\n|---|---|---|---|\n";
  md << "| Rodriguez-Teiles et al. [12] (superpixel baseline) | " << fmt("%.4f", ss.mean() / 1000) << " | "
     << fmt("%.4f", ss.stddev() / 1000) << " | " << ss.frames << " |\n";
  md << "| our method (UDCP) | " << fmt("%.4f", su.mean() / 1000) << " | " << fmt("%.4f", su.stddev() / 1000) << " | "
     << su.frames << " |\n\n";
  md << "UDCP is **" << fmt("%.1f", su.mean() > 0 ? ss.mean() / su.mean() : 0.0) << "x** faster than the baseline (the paper: 25x offline, 19x online).\n\n";
  if (su.scored > 0) {
    md << "| method | safe escape (circle in true free space) | no escape found | free-mask balanced accuracy |\n|---|---|---|---|\n";
    for (auto [name, s] : {std::pair{"superpixel baseline [12]", &ss}, std::pair{"UDCP", &su}}) {
      md << "| " << name << " | " << s->safe << "/" << s->scored << " (" << fmt("%.1f", 100.0 * s->safe / s->scored)
         << "%) | " << s->no_escape << "/" << s->frames << " (" << fmt("%.1f", 100.0 * s->no_escape / s->frames) << "%) | "
         << fmt("%.3f", s->balanced_accuracy / s->scored) << " |\n";
    }
    md << "\n";
  }
  std::cout << md.str();
  write_file_atomic((fs::path(o.out) / "compare.md").string(), md.str());
  return kExitOk;
}

const bool kRegistered = register_command([](CLI::App& app) {
  auto* sub = app.add_subcommand("compare", "UDCP (paper 000) against the superpixel baseline [12]: time per frame and safe escapes");
  auto o = std::make_shared<CompareOptions>();
  sub->add_option("input", o->input, "synthetic[:seed], a directory with images/ and masks/, or any avoid INPUT")->required();
  sub->add_option("--masks", o->masks, "ground-truth masks (files, directories or globs), paired with the images by file stem");
  sub->add_option("--mask-kind", o->mask_kind, "suim (colour classes, BW = free) or binary (255 = free)")
      ->check(CLI::IsMember({"suim", "binary"}));
  sub->add_option("--model", o->model, "baseline water model; default: train on the first half of the labelled frames");
  sub->add_option("--baseline-config", o->baseline_config, "YAML config of the superpixel baseline");
  sub->add_option("--frames", o->frames, "frames of a stream (synthetic default 120)")->check(CLI::PositiveNumber);
  sub->add_option("-o,--out", o->out, "output directory (compare.md, compare.mp4)");
  o->config.add_to(*sub);
  sub->add_flag("--no-video", o->no_video, "do not write compare.mp4");
  sub->add_flag("--overwrite", o->overwrite, "replace a non-empty output directory");
  return [o]() { return run_compare(*o); };
});

}  // namespace
}  // namespace tidewatch::cli
