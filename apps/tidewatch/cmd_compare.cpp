// `tidewatch compare INPUT`: the UDCP method of paper 000 against the superpixel baseline [12] on the same
// frames -- Tables I/II (time per frame on one core, mean and std, ratio), the safe-escape share where
// ground truth exists, and a side-by-side video.
//
// Ground truth: `synthetic[:seed]` (the renderer's free-space truth) or labelled images (a directory with
// images/ and masks/ as SUIM, or INPUT with --masks). Without --model the baseline is evaluated by k-fold
// cross-validation over contiguous blocks (default 2: trained on the first half and tested on the second,
// then trained on the second and tested on the first), so every labelled frame is tested once by a model
// that did not see it; `--folds 1` keeps the single split (first half trains, second half tests).
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numeric>
#include <sstream>
#include <tuple>
#include <utility>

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
  int folds = 2;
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
    ConfigOptions{o.baseline_config, {}, {}}.apply(list);
  }
  bool independent = false;
  std::string what;
  auto frames = load_frames(o, independent, what);
  if (frames.empty()) throw UserError(kExitInput, o.input + ": no frames");
  prepare_output_dir(o.out, o.overwrite);

  // Folds: contiguous blocks [begin, end) of test frames, each with the baseline model used on it. A given
  // model tests every frame; otherwise block k is tested by a model trained on the frames outside it
  // (--folds 1: the first half trains, the second half tests).
  struct Fold {
    std::size_t begin = 0, end = 0;
    baseline::WaterModel model;
    std::string note;
  };
  std::vector<Fold> folds;
  const auto range_text = [](std::size_t a, std::size_t b) {  // frames [a, b)
    return b - a == 1 ? "frame " + std::to_string(a) : "frames " + std::to_string(a) + "-" + std::to_string(b - 1);
  };
  if (!o.model.empty()) {
    Fold f;
    f.end = frames.size();
    try {
      f.model = baseline::load_model(o.model);
    } catch (const baseline::ModelError& e) {
      throw UserError(kExitInput, e.what());
    }
    f.note = "baseline model " + o.model + "; all frames tested";
    folds.push_back(std::move(f));
  } else {
    if (frames.front().truth.empty()) throw UserError(kExitUsage, "compare: no ground truth to train the baseline on; pass --model FILE");
    if (frames.size() < 2) throw UserError(kExitInput, "compare: need at least 2 labelled frames (train on half, test on half)");
    const std::size_t k = static_cast<std::size_t>(o.folds);
    if (k > frames.size()) {
      throw UserError(kExitUsage, "compare: --folds " + std::to_string(k) + " needs at least as many labelled frames, have " +
                                      std::to_string(frames.size()));
    }
    const auto train = [&](std::size_t test_begin, std::size_t test_end) {
      std::vector<baseline::TrainingSample> samples;
      for (std::size_t i = 0; i < frames.size(); ++i) {
        if (i >= test_begin && i < test_end) continue;
        samples.push_back({frames[i].bgr, frames[i].truth, std::to_string(frames[i].index)});
      }
      try {
        return baseline::train_water_model(samples, sp).model;
      } catch (const std::exception& e) {
        throw UserError(kExitInput, std::string("compare: training the baseline failed: ") + e.what());
      }
    };
    if (k == 1) {
      Fold f;
      f.begin = frames.size() / 2;
      f.end = frames.size();
      f.model = train(f.begin, f.end);
      f.note = "baseline trained on " + range_text(0, f.begin) + " (first half), both methods tested on " +
               range_text(f.begin, f.end) + " (second half)";
      folds.push_back(std::move(f));
    } else {
      for (std::size_t i = 0; i < k; ++i) {
        Fold f;
        f.begin = frames.size() * i / k;
        f.end = frames.size() * (i + 1) / k;
        f.model = train(f.begin, f.end);
        std::string trained;
        if (f.begin > 0) trained += range_text(0, f.begin);
        if (f.end < frames.size()) trained += (trained.empty() ? "" : " and ") + range_text(f.end, frames.size());
        f.note = "trained on " + trained + ", tested on " + range_text(f.begin, f.end);
        folds.push_back(std::move(f));
      }
    }
  }
  std::string training_note;
  if (folds.size() == 1) {
    training_note = folds.front().note;
  } else {
    training_note = std::to_string(folds.size()) + "-fold cross-validation over contiguous blocks, so every frame is tested once by a baseline model that was not trained on it: ";
    for (std::size_t i = 0; i < folds.size(); ++i) training_note += (i ? "; " : "") + folds[i].note;
  }

  // Both methods on the same frames, one core. Per fold, three passes over the test frames:
  //  1. UDCP alone, as it runs on a vehicle: its buffers warm from the previous frame, each frame read
  //     from memory (timing only);
  //  2. both methods alternating per frame, UDCP first, so each UDCP frame starts with the caches that
  //     the baseline's previous frame evicted (the baseline's time, the "UDCP after the baseline" time,
  //     the quality scores and the video come from this pass);
  //  3. UDCP alone again, so the two alone passes bracket the baseline's in time and a change of the
  //     machine's speed during the fold hits both methods alike.
  cv::setNumThreads(1);
  Stats su, ss, su_alone;
  std::vector<std::pair<Stats, Stats>> per_fold;  // (UDCP, baseline) of each fold
  PartialVideo video((fs::path(o.out) / "compare.mp4").string(), 15.0);
  const auto time_alone = [&](AvoidMethod& method, const Fold& fold) {
    method.process(frames[fold.begin].bgr, 0, 0.0, false);  // warm-up, not timed
    method.reset();
    for (std::size_t i = fold.begin; i < fold.end; ++i) {
      if (independent) method.reset();
      su_alone.ms.push_back(method.process(frames[i].bgr, frames[i].index, frames[i].time_s, false).total_ms);
    }
    method.reset();
  };
  for (const Fold& fold : folds) {
    auto udcp = make_udcp_method(config);
    auto superpixel = make_superpixel_method(sp, fold.model, config);
    time_alone(*udcp, fold);
    // Warm-up on the first test frame (buffers, lazy initialisation), not timed.
    udcp->process(frames[fold.begin].bgr, 0, 0.0, false);
    superpixel->process(frames[fold.begin].bgr, 0, 0.0, false);
    udcp->reset();
    superpixel->reset();
    Stats fu, fs_;
    for (std::size_t i = fold.begin; i < fold.end; ++i) {
      const Labelled& f = frames[i];
      if (independent) {
        udcp->reset();
        superpixel->reset();
      }
      const auto a = udcp->process(f.bgr, f.index, f.time_s, !o.no_video);
      const auto b = superpixel->process(f.bgr, f.index, f.time_s, !o.no_video);
      for (auto [r, s, fold_stats] : {std::tuple{&a, &su, &fu}, std::tuple{&b, &ss, &fs_}}) {
        for (Stats* st : {s, fold_stats}) {
          ++st->frames;
          st->ms.push_back(r->total_ms);
          st->no_escape += r->control.source != EscapeSource::kRoi;
          if (!f.truth.empty() && r->processed) {
            const auto score = baseline::score_frame(r->frame, f.truth);
            ++st->scored;
            st->safe += score.safe_escape;
            st->balanced_accuracy += score.balanced_accuracy;
          }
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
    per_fold.emplace_back(fu, fs_);
    time_alone(*udcp, fold);
  }
  video.commit();
  cv::setNumThreads(-1);

  std::ostringstream md;
  const auto seconds = [](const Stats& s) { return fmt("%.5f", s.mean() / 1000) + " | " + fmt("%.5f", s.stddev() / 1000); };
  const auto ratio = [&](const Stats& s) { return fmt("%.1f", s.mean() > 0 ? ss.mean() / s.mean() : 0.0); };
  md << "## tidewatch compare: " << what << "\n\n" << training_note
     << ". Per-frame time on one core (cv::setNumThreads(1)), both methods in the same run, after one untimed "
        "warm-up frame per pass. UDCP is timed alone (a pass over the test frames before and one after the "
        "baseline's, as it runs on a vehicle) and right after each baseline frame (its caches evicted).\n\n";
  md << "| method | average time (s) | std. deviation (s) | frames |\n|---|---|---|---|\n";
  md << "| Rodriguez-Teiles et al. [12] (superpixel baseline) | " << seconds(ss) << " | " << ss.frames << " |\n";
  md << "| our method (UDCP) | " << seconds(su_alone) << " | " << su.frames << " |\n";
  md << "| our method (UDCP), right after each baseline frame | " << seconds(su) << " | " << su.frames << " |\n\n";
  md << "UDCP is **" << ratio(su_alone) << "x** faster than the baseline (the paper: 25x offline, 19x online); "
     << ratio(su) << "x when it runs right after each baseline frame.\n\n";
  if (su.scored > 0) {
    md << "| method | safe escape (circle in true free space) | no escape found | free-mask balanced accuracy |\n|---|---|---|---|\n";
    for (auto [name, s] : {std::pair{"superpixel baseline [12]", &ss}, std::pair{"UDCP", &su}}) {
      md << "| " << name << " | " << s->safe << "/" << s->scored << " (" << fmt("%.1f", 100.0 * s->safe / s->scored)
         << "%) | " << s->no_escape << "/" << s->frames << " (" << fmt("%.1f", 100.0 * s->no_escape / s->frames) << "%) | "
         << fmt("%.3f", s->balanced_accuracy / s->scored) << " |\n";
    }
    md << "\n";
    if (per_fold.size() > 1) {
      md << "Safe escapes per fold (baseline / UDCP):";
      for (std::size_t i = 0; i < per_fold.size(); ++i) {
        const auto& [fu, fb] = per_fold[i];
        md << (i ? ";" : "") << " " << range_text(folds[i].begin, folds[i].end) << ": " << fb.safe << "/" << fb.scored << " / "
           << fu.safe << "/" << fu.scored;
      }
      md << ".\n\n";
    }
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
  sub->add_option("--model", o->model, "baseline water model (all frames tested); default: trained per fold on the labelled frames");
  sub->add_option("--folds", o->folds,
                  "cross-validation folds over contiguous blocks of the labelled frames (2: train on one half, test on the "
                  "other, both ways); 1 = first half trains, second half tests")
      ->check(CLI::Range(1, 10));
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
