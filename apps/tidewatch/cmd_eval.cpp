// `tidewatch eval [--table1] DIR... [-c FILE] [--set k=v]... [-o OUT] [--frames N] [--modd2-annotations ROOT]
//                 [--protocol paper|modd2] [--sweep-bin-width W,W,...] [--plot NAME]`
// Runs the stereo detector once per frame of each sequence, then the tracker variants on the cached
// detections, and evaluates the reported boxes against the ground truth (paper 002, section 4):
// synthetic sequences carry ground_truth/%08d.json (with distances); real MODD2 sequences need
// --modd2-annotations ROOT (annotationsV2_rectified), and their ground-truth distance is the median
// stereo depth of the above-water points inside the box. With --table1 the paper's rows (raw detections,
// Munkres alpha = 1, Munkres + depth fingerprint) and rows for the additions are printed as markdown.
#include <Eigen/Dense>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli.hpp"
#include "output_files.hpp"
#include "tidewatch/eval/metrics.hpp"
#include "tidewatch/eval/modd2_truth.hpp"
#include "tidewatch/eval/surface_tracking_config.hpp"
#include "tidewatch/io/modd2_annotations.hpp"
#include "tidewatch/io/stereo_sequence.hpp"
#include "tidewatch/sim/maritime_score.hpp"
#include "tidewatch/sim/maritime_truth.hpp"
#include "tidewatch/surface/detector.hpp"
#include "tidewatch/tracking/from_surface.hpp"
#include "tidewatch/tracking/tracker.hpp"

namespace tidewatch::cli {
namespace {

namespace fs = std::filesystem;

surface::StereoGeometry geometry_of(const io::Rectification& r) {
  // The sequence / the renderer hand over rectified images: no maps here.
  return surface::rectified_stereo_geometry(r.image_size, r.Q, r.P1);
}

/// One sequence after detection: everything the tracker variants and the evaluation need.
struct CachedSequence {
  std::string name;
  std::vector<tracking::FrameInput> inputs;
  std::vector<eval::EvalFrame> truth;  ///< reported boxes filled per variant
  long distances_from_stereo = 0;      ///< MODD2: ground-truth distances from the stereo cloud
};

CachedSequence detect_sequence(const std::string& dir, const eval::SurfaceTrackingConfig& config, int max_frames,
                               const std::string& modd2_root, bool quiet) {
  io::StereoSequence seq = io::StereoSequence::open(dir);
  const surface::StereoGeometry geometry = geometry_of(seq.rectification());
  surface::SurfaceDetector detector(config.surface, geometry);
  CachedSequence c;
  c.name = fs::path(dir).filename().string();
  if (c.name.empty()) c.name = fs::path(dir).parent_path().filename().string();
  const int frames = max_frames > 0 ? std::min(max_frames, seq.size()) : seq.size();
  Progress progress("eval " + c.name + ": frame", frames, !quiet);
  for (int i = 0; i < frames; ++i) {
    const io::StereoFrame f = seq.read(i);
    std::optional<surface::ImuAttitude> imu;
    if (f.imu) imu = surface::ImuAttitude{f.imu->roll_rad, f.imu->pitch_rad, f.imu->has_yaw ? f.imu->yaw_rad : 0.0};
    const surface::DetectionResult r = detector.detect_stereo(f.left, f.right, imu);
    tracking::FrameInput input;
    input.detections = tracking::detections_from_surface(r);
    if (f.imu && f.imu->has_yaw) input.yaw_rad = f.imu->yaw_rad;
    c.inputs.push_back(std::move(input));

    eval::EvalFrame truth;
    const std::string json_path = seq.ground_truth_path(i);
    if (!json_path.empty()) {
      const sim::MaritimeFrameTruth t = sim::read_maritime_truth(json_path);
      // The system's range applies to the nearest surface point (the cloud is cut at max_range_m).
      for (const auto& o : t.obstacles) {
        // Mostly hidden behind a nearer obstacle: not counted, as in `detect --score` (sim/maritime_score).
        const bool occluded = o.visible_fraction >= 0 && o.visible_fraction < sim::ScoreOptions{}.min_visible_fraction;
        truth.ground_truth.push_back(eval::GroundTruthBox{o.box_px, o.nearest_m, o.id, occluded});
      }
      truth.sea_edge_px = t.sea_edge;
    } else if (!modd2_root.empty()) {
      truth = eval::eval_frame_from_modd2(io::read_modd2_annotation(io::modd2_annotation_path(modd2_root, c.name, f.index)));
      for (auto& g : truth.ground_truth) {
        g.distance_m = tracking::cloud_median_depth_in_box(r.above_water.points, geometry.p1, g.box_px);
        if (g.distance_m) ++c.distances_from_stereo;
      }
    } else {
      throw UserError(kExitInput, dir + ": frame " + io::frame_number(f.index) +
                                      " has no ground_truth/%08d.json; for MODD2 give --modd2-annotations ROOT");
    }
    c.truth.push_back(std::move(truth));
    progress.update(i + 1);
  }
  progress.finish();
  return c;
}

struct Variant {
  std::string name;
  bool raw = false;  ///< raw detections, no tracker
  tracking::TrackerConfig tracker;
};

/// Evaluates one variant on one sequence; also returns per-frame FP and confirmed-track counts.
eval::SequenceMetrics run_variant(const CachedSequence& c, const Variant& v, const eval::EvalOptions& options,
                                  std::vector<int>* fp_per_frame = nullptr, std::vector<int>* tracks_per_frame = nullptr) {
  std::vector<eval::EvalFrame> frames = c.truth;
  std::vector<eval::FrameEvaluation> evaluations;
  std::optional<tracking::Tracker> tracker;
  if (!v.raw) tracker.emplace(v.tracker);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (v.raw) {
      frames[i].reported = eval::reported_from_detections(c.inputs[i].detections);
    } else {
      const tracking::TrackerStepResult step = tracker->step(c.inputs[i]);
      frames[i].reported = eval::reported_from_tracks(step.tracks);
    }
    evaluations.push_back(eval::evaluate_frame(frames[i], options));
    if (fp_per_frame) fp_per_frame->push_back(evaluations.back().fp);
    if (tracks_per_frame) tracks_per_frame->push_back(static_cast<int>(frames[i].reported.size()));
  }
  return eval::summarise_sequence(c.name, frames, evaluations, options.min_iou);
}

std::vector<Variant> table1_variants(const tracking::TrackerConfig& base) {
  std::vector<Variant> v;
  v.push_back({"detections", true, base});
  Variant munkres{"Munkres algorithm (α = 1)", false, base};
  munkres.tracker.association.alpha = 1.0;
  munkres.tracker.kalman.enabled = false;
  munkres.tracker.ego_motion.enabled = false;
  munkres.tracker.solver = "hungarian";
  v.push_back(munkres);
  Variant fp{"Munkres+depth fingerprint", false, munkres.tracker};
  fp.tracker.association.alpha = base.association.alpha < 1.0 ? base.association.alpha : 0.5;
  v.push_back(fp);
  Variant kalman{"+ Kalman prediction", false, fp.tracker};
  kalman.tracker.kalman.enabled = true;
  v.push_back(kalman);
  Variant ego{"+ ego-motion (IMU yaw)", false, fp.tracker};
  ego.tracker.ego_motion.enabled = true;
  v.push_back(ego);
  Variant both{"+ Kalman + ego-motion", false, kalman.tracker};
  both.tracker.ego_motion.enabled = true;
  v.push_back(both);
  Variant greedy{"greedy assignment + depth fingerprint", false, fp.tracker};
  greedy.tracker.solver = "greedy";
  v.push_back(greedy);
  return v;
}

/// Per-frame FP of two variants and the number of confirmed tracks, as a PNG line plot.
void write_plot(const std::string& path, const std::string& title, const std::vector<std::pair<std::string, std::vector<int>>>& series) {
  const int w = 900, h = 360, left = 50, right = 20, top = 40, bottom = 40;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  std::size_t n = 0;
  int ymax = 1;
  for (const auto& s : series) {
    n = std::max(n, s.second.size());
    for (int v : s.second) ymax = std::max(ymax, v);
  }
  const auto px = [&](std::size_t i, int v) {
    const double x = left + (n > 1 ? static_cast<double>(i) / (n - 1) : 0.0) * (w - left - right);
    const double y = h - bottom - static_cast<double>(v) / ymax * (h - top - bottom);
    return cv::Point2d(x, y);
  };
  cv::line(img, {left, h - bottom}, {w - right, h - bottom}, cv::Scalar(0, 0, 0), 1);
  cv::line(img, {left, top}, {left, h - bottom}, cv::Scalar(0, 0, 0), 1);
  for (int v = 0; v <= ymax; v += std::max(1, ymax / 5)) {
    cv::putText(img, std::to_string(v), px(0, v) + cv::Point2d(-30, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
  }
  cv::putText(img, "frame (0.." + std::to_string(n ? n - 1 : 0) + ")", {w / 2 - 40, h - 12}, cv::FONT_HERSHEY_SIMPLEX,
              0.45, cv::Scalar(0, 0, 0));
  cv::putText(img, title, {left, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const cv::Scalar colours[] = {cv::Scalar(40, 40, 220), cv::Scalar(200, 120, 0), cv::Scalar(40, 160, 40)};
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k].second;
    for (std::size_t i = 1; i < s.size(); ++i) cv::line(img, px(i - 1, s[i - 1]), px(i, s[i]), colours[k % 3], 2, cv::LINE_AA);
    cv::putText(img, series[k].first, {w - 330, top + 16 * static_cast<int>(k)}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                colours[k % 3], 1, cv::LINE_AA);
  }
  if (!cv::imwrite(path, img)) throw UserError(kExitOutput, path + ": cannot write the plot");
}

struct Options {
  std::vector<std::string> sequences;
  bool table1 = false;
  std::string out;
  bool overwrite = false;
  bool quiet = false;
  int frames = -1;
  std::string protocol = "paper";
  std::string modd2_root;
  std::vector<double> sweep_bin_width;
  std::string plot;
  ConfigOptions config;
};

int run(const Options& opts) {
  eval::SurfaceTrackingConfig config = load_config<eval::SurfaceTrackingConfig>(opts.config);
  if (opts.protocol == "modd2") {
    // The official MODD2 rules replace the protocol fields (after -c/--set, which apply to eval.* too).
    config.eval = eval::modd2_protocol();
  }
  try {
    config.validate();
  } catch (const ConfigError& e) {
    throw UserError(kExitConfig, e.what());
  }
  if (!opts.out.empty()) prepare_output_dir(opts.out, opts.overwrite);

  std::vector<CachedSequence> cached;
  for (const std::string& dir : opts.sequences) {
    try {
      cached.push_back(detect_sequence(dir, config, opts.frames, opts.modd2_root, opts.quiet));
    } catch (const UserError&) {
      throw;
    } catch (const ConfigError& e) {
      throw UserError(kExitConfig, e.what());
    } catch (const std::exception& e) {
      const std::string what = e.what();
      // The readers' messages name the file or directory already; name the sequence only otherwise.
      throw UserError(kExitInput, what.rfind(dir, 0) == 0 ? what : dir + ": " + what);
    }
  }

  std::vector<Variant> variants;
  if (opts.table1) {
    variants = table1_variants(config.tracking);
  } else {
    variants.push_back({"tracker (config)", false, config.tracking});
  }
  std::ostringstream csv;
  csv << "variant,sequence,frames,has_obstacles,tp,fp,fn,afp,f_score,mota,idf1,id_switches,hota,det_a,ass_a\n";
  std::vector<eval::Table1Row> rows;
  for (const Variant& v : variants) {
    std::vector<eval::SequenceMetrics> per_seq;
    for (const CachedSequence& c : cached) {
      per_seq.push_back(run_variant(c, v, config.eval));
      const eval::SequenceMetrics& s = per_seq.back();
      char line[512];
      std::snprintf(line, sizeof line, "\"%s\",%s,%d,%d,%ld,%ld,%ld,%.4f,%.4f,%s,%s,%ld,%s,%.4f,%.4f\n", v.name.c_str(),
                    s.name.c_str(), s.frames, s.has_obstacles ? 1 : 0, s.tp, s.fp, s.fn, s.afp, s.f_score,
                    s.mot.mota ? std::to_string(*s.mot.mota).c_str() : "", s.mot.idf1 ? std::to_string(*s.mot.idf1).c_str() : "",
                    s.mot.id_switches, s.hota.hota ? std::to_string(*s.hota.hota).c_str() : "", s.hota.det_a, s.hota.ass_a);
      csv << line;
    }
    rows.push_back({v.name, eval::summarise_table1(per_seq)});
  }
  eval::Table1Format format;
  format.mot_columns = true;
  std::string md = "Protocol: " + opts.protocol + " (min IoU " + std::to_string(config.eval.min_iou).substr(0, 4) +
                   "), " + std::to_string(cached.size()) + " sequences.\n\n" + eval::format_table1_markdown(rows, format);

  // Fingerprint bin-width sweep on the "Munkres+depth fingerprint" row.
  if (!opts.sweep_bin_width.empty()) {
    std::vector<eval::Table1Row> sweep;
    Variant base = opts.table1 ? variants[2] : variants[0];
    for (double w : opts.sweep_bin_width) {
      Variant v = base;
      v.tracker.fingerprint.bin_width_m = w;
      try {
        v.tracker.validate();
      } catch (const ConfigError& e) {
        throw UserError(kExitUsage, std::string("--sweep-bin-width: ") + e.what());
      }
      std::vector<eval::SequenceMetrics> per_seq;
      for (const CachedSequence& c : cached) per_seq.push_back(run_variant(c, v, config.eval));
      char name[96];
      std::snprintf(name, sizeof name, "%s, bin %.3g m (range ±%.3g m)", base.name.c_str(), w, v.tracker.fingerprint.range_m);
      sweep.push_back({name, eval::summarise_table1(per_seq)});
    }
    md += "\nFingerprint bin-width sweep:\n\n" + eval::format_table1_markdown(sweep, format);
  }
  std::cout << md;

  if (!opts.out.empty()) {
    std::ofstream(fs::path(opts.out) / "table1.md") << md;
    std::ofstream(fs::path(opts.out) / "sequences.csv") << csv.str();
    // Plot: the named sequence, else the first one with obstacles.
    const CachedSequence* plot = nullptr;
    for (const CachedSequence& c : cached) {
      if (c.name == opts.plot) plot = &c;
    }
    if (!plot) {
      for (const CachedSequence& c : cached) {
        bool any = false;
        for (const auto& t : c.truth) any = any || !t.ground_truth.empty();
        if (any && !plot) plot = &c;
      }
    }
    if (plot && opts.table1) {
      std::vector<int> fp_raw, fp_fp, tracks;
      run_variant(*plot, variants[0], config.eval, &fp_raw);
      run_variant(*plot, variants[2], config.eval, &fp_fp, &tracks);
      write_plot((fs::path(opts.out) / ("fp_per_frame_" + plot->name + ".png")).string(), plot->name,
                 {{"FP, raw detections", fp_raw}, {"FP, Munkres+fingerprint", fp_fp}, {"confirmed tracks", tracks}});
    }
  }
  return kExitOk;
}

const bool kRegistered = register_command([](CLI::App& app) {
  auto* sub = app.add_subcommand("eval", "evaluate detection + tracking against ground truth; Table 1 of paper 002");
  auto opts = std::make_shared<Options>();
  sub->add_option("sequences", opts->sequences, "MODD2-layout stereo directories (synthetic: with ground_truth/)")
      ->required();
  sub->add_flag("--table1", opts->table1, "the paper's rows (detections, Munkres alpha=1, +fingerprint) and the additions");
  sub->add_option("-o,--output", opts->out, "output directory: table1.md, sequences.csv, fp_per_frame_SEQ.png");
  sub->add_flag("--overwrite", opts->overwrite, "allow a non-empty output directory");
  sub->add_flag("-q,--quiet", opts->quiet, "no progress line");
  sub->add_option("--frames", opts->frames, "evaluate at most N frames per sequence")->check(CLI::Range(1, 100000000));
  sub->add_option("--protocol", opts->protocol, "paper (IoU 0.5, 20 m) or modd2 (official MODD2 rules)")
      ->check(CLI::IsMember({"paper", "modd2"}));
  sub->add_option("--modd2-annotations", opts->modd2_root,
                  "MODD2 annotationsV2_rectified directory for sequences without ground_truth/*.json");
  sub->add_option("--sweep-bin-width", opts->sweep_bin_width, "fingerprint bin widths to compare, m")->delimiter(',');
  sub->add_option("--plot", opts->plot, "sequence (directory name) for the per-frame FP plot");
  opts->config.add_to(*sub);
  return [opts]() { return run(*opts); };
});

}  // namespace
}  // namespace tidewatch::cli
