// `tidewatch compare INPUT`: the UDCP method of paper 000 against the superpixel baseline [12] on the same
// frames -- Tables I/II (time per frame on one core, mean and std, ratio), the safe-escape share where
// ground truth exists, and a side-by-side video.
//
// Ground truth: `synthetic[:seed]` (the renderer's free-space truth) or labelled images (a directory with
// images/ and masks/ as SUIM, or INPUT with --masks). Without --model the baseline is evaluated by k-fold
// cross-validation over contiguous blocks (default 2: trained on the first half and tested on the second,
// then trained on the second and tested on the first), so every labelled frame is tested once by a model
// that did not see it; `--folds 1` keeps the single split (first half trains, second half tests).
// SIGINT/SIGTERM stop the run after the current frame: the video and the tables cover the frames done.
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
#include "interrupt.hpp"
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

// The frames of a run and what they are.
struct FrameSet {
  std::vector<Labelled> frames;
  bool independent = false;  // photographs, not a stream: no state carried between frames
  std::string what;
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
  void add(const MethodResult& r, const cv::Mat& truth) {
    ++frames;
    ms.push_back(r.total_ms);
    no_escape += r.control.source != EscapeSource::kRoi;
    if (!truth.empty() && r.processed) {
      const auto score = baseline::score_frame(r.frame, truth);
      ++scored;
      safe += score.safe_escape;
      balanced_accuracy += score.balanced_accuracy;
    }
  }
};

// ---- the frames ------------------------------------------------------------------------------------------

FrameSet load_synthetic(int seed, int frames) {
  sim::UnderwaterSimConfig sc;
  sc.seed = seed;
  sc.frames = frames;
  sim::SyntheticFrameSource src(sc);
  FrameSet set;
  io::Frame f;
  while (!interrupt_requested() && src.read(f)) {
    set.frames.push_back({f.bgr.clone(), src.truth().free_mask.clone(), f.index, f.time_s, ""});
  }
  set.what = "synthetic stream (seed " + std::to_string(seed) + ", " + std::to_string(set.frames.size()) +
             " frames, free-space truth of the renderer)";
  return set;
}

FrameSet load_labelled_images(const std::vector<std::string>& image_args, const std::vector<std::string>& mask_args,
                              const std::string& mask_kind) {
  const auto kind = baseline::parse_mask_kind(mask_kind);
  const auto pairs = pair_files(expand_inputs(image_args, "images"), expand_inputs(mask_args, "--masks"), "stem");
  FrameSet set;
  int i = 0;
  for (const auto& [im, mk] : pairs) {
    if (interrupt_requested()) break;
    Labelled l;
    l.bgr = cv::imread(im, cv::IMREAD_COLOR);
    const cv::Mat raw = cv::imread(mk, kind == baseline::MaskKind::kSuim ? cv::IMREAD_COLOR : cv::IMREAD_GRAYSCALE);
    if (l.bgr.empty()) throw UserError(kExitInput, im + ": cannot read image");
    if (raw.empty()) throw UserError(kExitInput, mk + ": cannot read mask");
    l.truth = baseline::free_mask_from(raw, kind);
    l.index = i++;
    l.name = fs::path(im).stem().string();
    set.frames.push_back(l);
  }
  set.independent = true;
  set.what = std::to_string(set.frames.size()) + " labelled images (" + mask_kind + " masks)";
  return set;
}

FrameSet load_unlabelled(const std::string& input, int frames) {
  auto src = open_input(input, frames);
  FrameSet set;
  io::Frame f;
  while ((frames <= 0 || static_cast<int>(set.frames.size()) < frames) && !interrupt_requested() && src->read(f)) {
    set.frames.push_back({f.bgr.clone(), cv::Mat(), f.index, f.time_s, f.stem});
  }
  set.independent = src->is_image_set();
  set.what = src->name() + " (" + std::to_string(set.frames.size()) + " frames, no ground truth)";
  return set;
}

FrameSet load_frames(const CompareOptions& o) {
  int seed = 1;
  if (sim::parse_synthetic_spec(o.input, seed)) return load_synthetic(seed, o.frames);
  if (fs::is_directory(fs::path(o.input) / "images") && fs::is_directory(fs::path(o.input) / "masks") && o.masks.empty()) {
    return load_labelled_images({(fs::path(o.input) / "images").string()}, {(fs::path(o.input) / "masks").string()},
                                o.mask_kind);
  }
  if (!o.masks.empty()) return load_labelled_images({o.input}, o.masks, o.mask_kind);
  return load_unlabelled(o.input, o.frames);
}

// ---- the folds -----------------------------------------------------------------------------------------

// A contiguous block [begin, end) of test frames and the baseline model used on it.
struct Fold {
  std::size_t begin = 0, end = 0;
  baseline::WaterModel model;
  std::string note;
};

std::string range_text(std::size_t a, std::size_t b) {  // frames [a, b)
  return b - a == 1 ? "frame " + std::to_string(a) : "frames " + std::to_string(a) + "-" + std::to_string(b - 1);
}

baseline::WaterModel train_outside(const std::vector<Labelled>& frames, std::size_t test_begin, std::size_t test_end,
                                   const baseline::SuperpixelConfig& sp) {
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
}

// A given model tests every frame; otherwise block k is tested by a model trained on the frames outside it
// (--folds 1: the first half trains, the second half tests). Stops early on an interrupt.
std::vector<Fold> make_folds(const CompareOptions& o, const std::vector<Labelled>& frames,
                             const baseline::SuperpixelConfig& sp) {
  std::vector<Fold> folds;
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
    return folds;
  }
  if (frames.front().truth.empty()) throw UserError(kExitUsage, "compare: no ground truth to train the baseline on; pass --model FILE");
  if (frames.size() < 2) throw UserError(kExitInput, "compare: need at least 2 labelled frames (train on half, test on half)");
  const std::size_t k = static_cast<std::size_t>(o.folds);
  if (k > frames.size()) {
    throw UserError(kExitUsage, "compare: --folds " + std::to_string(k) + " needs at least as many labelled frames, have " +
                                    std::to_string(frames.size()));
  }
  if (k == 1) {
    Fold f;
    f.begin = frames.size() / 2;
    f.end = frames.size();
    f.model = train_outside(frames, f.begin, f.end, sp);
    f.note = "baseline trained on " + range_text(0, f.begin) + " (first half), both methods tested on " +
             range_text(f.begin, f.end) + " (second half)";
    folds.push_back(std::move(f));
    return folds;
  }
  for (std::size_t i = 0; i < k && !interrupt_requested(); ++i) {
    Fold f;
    f.begin = frames.size() * i / k;
    f.end = frames.size() * (i + 1) / k;
    f.model = train_outside(frames, f.begin, f.end, sp);
    std::string trained;
    if (f.begin > 0) trained += range_text(0, f.begin);
    if (f.end < frames.size()) trained += (trained.empty() ? "" : " and ") + range_text(f.end, frames.size());
    f.note = "trained on " + trained + ", tested on " + range_text(f.begin, f.end);
    folds.push_back(std::move(f));
  }
  return folds;
}

std::string training_note(const std::vector<Fold>& folds) {
  if (folds.size() == 1) return folds.front().note;
  std::string note = std::to_string(folds.size()) + "-fold cross-validation over contiguous blocks, so every frame is tested once by a baseline model that was not trained on it: ";
  for (std::size_t i = 0; i < folds.size(); ++i) note += (i ? "; " : "") + folds[i].note;
  return note;
}

// ---- the passes --------------------------------------------------------------------------------------------

struct CompareStats {
  Stats udcp, baseline, udcp_alone;
  std::vector<std::pair<Stats, Stats>> per_fold;  // (UDCP, baseline) of each fold
  long test_frames = 0;                           // frames both methods were run on
};

// UDCP alone over a fold's test frames, as it runs on a vehicle: buffers warm from the previous frame, each
// frame read from memory (timing only).
void time_alone(AvoidMethod& method, const FrameSet& set, const Fold& fold, Stats& alone) {
  method.process(set.frames[fold.begin].bgr, 0, 0.0, false);  // warm-up, not timed
  method.reset();
  for (std::size_t i = fold.begin; i < fold.end && !interrupt_requested(); ++i) {
    if (set.independent) method.reset();
    const Labelled& f = set.frames[i];
    alone.ms.push_back(method.process(f.bgr, f.index, f.time_s, false).total_ms);
  }
  method.reset();
}

// Both methods alternating per frame, UDCP first, so each UDCP frame starts with the caches that the
// baseline's previous frame evicted (the baseline's time, the "UDCP after the baseline" time, the quality
// scores and the video come from this pass).
void alternate(AvoidMethod& udcp, AvoidMethod& superpixel, const FrameSet& set, const Fold& fold, bool want_view,
               CompareStats& st, PartialVideo& video) {
  // Warm-up on the first test frame (buffers, lazy initialisation), not timed.
  udcp.process(set.frames[fold.begin].bgr, 0, 0.0, false);
  superpixel.process(set.frames[fold.begin].bgr, 0, 0.0, false);
  udcp.reset();
  superpixel.reset();
  Stats fu, fb;
  for (std::size_t i = fold.begin; i < fold.end && !interrupt_requested(); ++i) {
    const Labelled& f = set.frames[i];
    if (set.independent) {
      udcp.reset();
      superpixel.reset();
    }
    const auto a = udcp.process(f.bgr, f.index, f.time_s, want_view);
    const auto b = superpixel.process(f.bgr, f.index, f.time_s, want_view);
    for (Stats* s : {&st.udcp, &fu}) s->add(a, f.truth);
    for (Stats* s : {&st.baseline, &fb}) s->add(b, f.truth);
    ++st.test_frames;
    if (want_view) {
      cv::Mat right = b.view;
      if (right.rows != a.view.rows) cv::resize(right, right, cv::Size(right.cols * a.view.rows / right.rows, a.view.rows));
      cv::Mat side;
      cv::hconcat(a.view, right, side);
      video.write(side);
    }
  }
  st.per_fold.emplace_back(fu, fb);
}

// Per fold, three passes over the test frames on one core: UDCP alone, both alternating, UDCP alone again
// (the two alone passes bracket the baseline's in time, so a change of the machine's speed during the fold
// hits both methods alike).
CompareStats run_passes(const FrameSet& set, const std::vector<Fold>& folds, const underwater::UnderwaterConfig& config,
                        const baseline::SuperpixelConfig& sp, bool want_view, PartialVideo& video) {
  CompareStats st;
  cv::setNumThreads(1);
  for (const Fold& fold : folds) {
    if (interrupt_requested()) break;
    auto udcp = make_udcp_method(config);
    auto superpixel = make_superpixel_method(sp, fold.model, config);
    time_alone(*udcp, set, fold, st.udcp_alone);
    alternate(*udcp, *superpixel, set, fold, want_view, st, video);
    time_alone(*udcp, set, fold, st.udcp_alone);
  }
  cv::setNumThreads(-1);
  return st;
}

// ---- the report ----------------------------------------------------------------------------------------------

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

std::string report(const FrameSet& set, const std::vector<Fold>& folds, const CompareStats& st) {
  const Stats &su = st.udcp, &ss = st.baseline;
  std::ostringstream md;
  const auto seconds = [](const Stats& s) { return fmt("%.5f", s.mean() / 1000) + " | " + fmt("%.5f", s.stddev() / 1000); };
  const auto ratio = [&](const Stats& s) { return fmt("%.1f", s.mean() > 0 ? ss.mean() / s.mean() : 0.0); };
  md << "## tidewatch compare: " << set.what << "\n\n" << training_note(folds)
     << ". Per-frame time on one core (cv::setNumThreads(1)), both methods in the same run, after one untimed "
        "warm-up frame per pass. UDCP is timed alone (a pass over the test frames before and one after the "
        "baseline's, as it runs on a vehicle) and right after each baseline frame (its caches evicted).\n\n";
  if (interrupt_requested()) {
    md << "Interrupted: the figures cover the " << st.test_frames << " test frames done.\n\n";
  }
  md << "| method | average time (s) | std. deviation (s) | frames |\n|---|---|---|---|\n";
  md << "| Rodriguez-Teiles et al. [12] (superpixel baseline) | " << seconds(ss) << " | " << ss.frames << " |\n";
  md << "| our method (UDCP) | " << seconds(st.udcp_alone) << " | " << su.frames << " |\n";
  md << "| our method (UDCP), right after each baseline frame | " << seconds(su) << " | " << su.frames << " |\n\n";
  md << "UDCP is **" << ratio(st.udcp_alone) << "x** faster than the baseline (the paper: 25x offline, 19x online); "
     << ratio(su) << "x when it runs right after each baseline frame.\n\n";
  if (su.scored == 0) return md.str();
  md << "| method | safe escape (circle in true free space) | no escape found | free-mask balanced accuracy |\n|---|---|---|---|\n";
  for (auto [name, s] : {std::pair{"superpixel baseline [12]", &ss}, std::pair{"UDCP", &su}}) {
    md << "| " << name << " | " << s->safe << "/" << s->scored << " (" << fmt("%.1f", 100.0 * s->safe / s->scored)
       << "%) | " << s->no_escape << "/" << s->frames << " (" << fmt("%.1f", 100.0 * s->no_escape / s->frames) << "%) | "
       << fmt("%.3f", s->balanced_accuracy / s->scored) << " |\n";
  }
  md << "\n";
  if (st.per_fold.size() > 1) {
    md << "Safe escapes per fold (baseline / UDCP):";
    for (std::size_t i = 0; i < st.per_fold.size(); ++i) {
      const auto& [fu, fb] = st.per_fold[i];
      md << (i ? ";" : "") << " " << range_text(folds[i].begin, folds[i].end) << ": " << fb.safe << "/" << fb.scored
         << " / " << fu.safe << "/" << fu.scored;
    }
    md << ".\n\n";
  }
  return md.str();
}

// ---- the command --------------------------------------------------------------------------------------------

int run_compare(const CompareOptions& o) {
  const auto config = load_config<underwater::UnderwaterConfig>(o.config);
  baseline::SuperpixelConfig sp;
  {
    ParamList list = describe(sp);
    ConfigOptions{o.baseline_config, {}, {}}.apply(list);
  }
  install_interrupt_handlers();
  const FrameSet set = load_frames(o);
  if (interrupt_requested()) return interrupted_exit_code();
  if (set.frames.empty()) throw UserError(kExitInput, o.input + ": no frames");
  prepare_output_dir(o.out, o.overwrite);
  const std::vector<Fold> folds = make_folds(o, set.frames, sp);
  if (interrupt_requested()) return interrupted_exit_code();

  PartialVideo video((fs::path(o.out) / "compare.mp4").string(), 15.0);
  const CompareStats st = run_passes(set, folds, config, sp, !o.no_video, video);
  video.finish();
  video.commit();
  const std::string md = report(set, folds, st);
  std::cout << md;
  write_file_atomic((fs::path(o.out) / "compare.md").string(), md);
  return interrupt_requested() ? interrupted_exit_code() : kExitOk;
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
