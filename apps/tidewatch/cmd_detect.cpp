// `tidewatch detect SEQUENCE [-c FILE] [--set k=v]... [-o OUT] [--save-cloud] [--frames N] [--overwrite]`:
// the surface-vessel obstacle detector of paper 002 (Algorithm 1) on a MODD2-layout stereo directory, a
// directory of point clouds (pcd/ply/bin, optional imu/), or `synthetic[:seed]` (rendered in memory).
// Writes OUT/detections.jsonl, OUT/annotated.mp4 and with --save-cloud OUT/clouds/%08d.ply; without -o
// the JSONL goes to stdout. --score compares the kept boxes with the ground truth (synthetic input, or
// SEQUENCE/ground_truth/%08d.json as `tidewatch sim maritime` writes) and prints F and aFP. See docs/surface.md.
//
// Exit codes (cli.hpp): 0 all frames processed; 2 bad command line (--save-cloud without -o, bad
// --imu-columns); 3 unreadable input (no such sequence, calibration missing a field or not matching the
// images, no frames, no frame processable); 4 output directory not empty / not writable; 5 invalid config
// (-c / --set); 6 finished but some frames were skipped (truncated cloud, left/right size mismatch: named on
// stderr, counted in the summary; a JPEG cut short is such a frame). A missing or unreadable IMU file is
// not an error: that frame uses the unconstrained fit with the camera-height prior and is counted ("IMU
// missing on N frames, unreadable on M"); an unreadable one is also named on stderr as the run goes and
// its reason goes to the frame's JSONL line ("imu_error").
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "cli.hpp"
#include "output_files.hpp"
#include "tidewatch/io/imu.hpp"
#include "tidewatch/io/point_cloud_io.hpp"
#include "tidewatch/io/point_cloud_sequence.hpp"
#include "tidewatch/io/stereo_calibration.hpp"
#include "tidewatch/io/stereo_sequence.hpp"
#include "tidewatch/core/quantile_histogram.hpp"
#include "tidewatch/sim/maritime_config.hpp"
#include "tidewatch/sim/maritime_renderer.hpp"
#include "tidewatch/sim/maritime_score.hpp"
#include "tidewatch/sim/maritime_truth.hpp"
#include "tidewatch/surface/config.hpp"
#include "tidewatch/surface/detector.hpp"

namespace tidewatch::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const bool kConfigRegistered =
    register_config_of<surface::SurfaceConfig>("surface", "the surface-vessel obstacle detector of paper 002 (`tidewatch detect`)");

surface::StereoGeometry geometry_from(const io::Rectification& r) {
  // The sequence / the renderer hand over rectified images: no maps here.
  return surface::rectified_stereo_geometry(r.image_size, r.Q, r.P1);
}

std::optional<surface::ImuAttitude> attitude(const std::optional<io::ImuSample>& s) {
  if (!s) return std::nullopt;
  return surface::ImuAttitude{s->roll_rad, s->pitch_rad, s->has_yaw ? s->yaw_rad : 0.0};
}

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

double round3(double v) { return std::round(v * 1000.0) / 1000.0; }

json frame_json(int frame, const std::string& name, const surface::DetectionResult& r, long dropped_nonfinite,
                bool imu_missing, const std::string& imu_error) {
  json j;
  j["frame"] = frame;
  j["name"] = name;
  const auto& p = r.plane;
  j["plane"] = {{"normal", vec(p.normal())},
                {"offset_m", p.offset()},
                {"inliers", p.inliers},
                {"inlier_ratio", round3(p.inlier_ratio)},
                {"angle_to_imu_deg", round3(p.angle_to_imu_deg)},
                {"iterations", p.iterations},
                {"fallback", p.used_imu_fallback ? "imu" : (p.used_level_fallback ? "level" : "none")},
                {"imu_constraint", p.used_imu_constraint},
                {"reason", p.reason}};
  {
    const auto& wl = r.water_level;
    json bands = json::array();
    for (const auto& b : wl.bands) bands.push_back({round3(b.forward_m), round3(b.level_m), b.points});
    j["water_level"] = {{"applied", wl.applied},
                        {"level_at_m", {round3(wl.level_at(5.0)), round3(wl.level_at(10.0)),
                                        round3(wl.level_at(15.0)), round3(wl.level_at(20.0))}},
                        {"bands", bands}};
  }
  j["imu"] = r.imu_available;
  j["imu_missing"] = imu_missing;
  if (imu_missing && !imu_error.empty()) j["imu_error"] = imu_error;
  j["points"] = {{"input", r.input_points},
                 {"in_range", r.cloud_points},
                 {"above_water", static_cast<long>(r.above_water.size())},
                 {"dropped_nonfinite", dropped_nonfinite},
                 {"marked_voxels", r.marked_voxels}};
  j["rejected"] = {{"floating", r.rejected_floating},
                   {"see_through", r.rejected_see_through},
                   {"slope", r.rejected_slope},
                   {"slope_slices", r.slope_slices},
                   {"reflection", r.reflections.dropped},
                   {"enclosed", r.enclosed.dropped},
                   {"bridged", r.bridge.joined},
                   {"crest", r.boxes.dropped_crest}};
  j["flanks"] = {{"widened", r.widened_flanks}};
  j["colour_growth"] = {{"grown", r.colour_growth.grown}};
  j["skirts"] = {{"found", r.skirts.found}, {"dropped", r.skirts.dropped}};
  j["upright_points"] = r.upright_points;
  j["hidden_base"] = {{"kept", r.kept_hidden_base}};
  json obs = json::array();
  for (std::size_t i = 0; i < r.obstacles.size(); ++i) {
    const auto& o = r.obstacles[i];
    json jo = {{"centre_m", vec(o.centre)},
               {"min_camera_m", vec(o.min_camera)},
               {"max_camera_m", vec(o.max_camera)},
               {"min_plane_m", vec(o.min_plane)},
               {"max_plane_m", vec(o.max_plane)},
               {"range_m", o.range_m},
               {"centre_range_m", o.centre_range_m},
               {"points", o.point_count},
               {"support", {{"rays", o.support.rays}, {"beyond", o.support.beyond}}},
               {"base_hidden", o.base_hidden}};
    if (o.rise.fitted) jo["rise"] = {{"angle_deg", o.rise.angle_deg}, {"correlation", o.rise.correlation}};
    if (i < r.boxes.boxes.size()) {
      const auto& b = r.boxes.boxes[i];
      jo["box_px"] = json::array({b.x, b.y, b.width, b.height});
      jo["box_kept"] = static_cast<bool>(r.boxes.kept[i]);
    }
    if (i < r.reflections.checks.size() && r.reflections.checks[i].checked) {
      // The mirror test's reading; the colour fields only where they were computed (never NaN).
      const auto& c = r.reflections.checks[i];
      json jr = {{"of", c.object}, {"dropped", c.reflection}};
      if (std::isfinite(c.contrast)) jr["contrast"] = c.contrast;
      if (std::isfinite(c.colour_share)) jr["colour_share"] = c.colour_share;
      if (std::isfinite(c.colour_residual)) jr["colour_residual"] = c.colour_residual;
      if (std::isfinite(c.strip_depth_m)) jr["strip_depth_m"] = c.strip_depth_m;
      if (std::isfinite(c.strip_contrast)) jr["strip_contrast"] = c.strip_contrast;
      if (std::isfinite(c.mix_residual)) {
        jr["mix_object_share"] = c.mix_object_share;
        jr["mix_water_share"] = c.mix_water_share;
        jr["mix_residual"] = c.mix_residual;
      }
      if (c.object_bgr.allFinite() && c.water_bgr.allFinite() && c.candidate_bgr.allFinite()) {
        const auto bgr = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
        jr["object_bgr"] = bgr(c.object_bgr);
        jr["water_bgr"] = bgr(c.water_bgr);
        jr["candidate_bgr"] = bgr(c.candidate_bgr);
      }
      jo["reflection"] = jr;
    }
    if (i < r.enclosed.checks.size() && r.enclosed.checks[i].checked) {
      const auto& c = r.enclosed.checks[i];
      jo["enclosed"] = {{"by", c.enclosing},
                        {"ring_px", c.ring_pixels},
                        {"ring_matched", c.ring_matched},
                        {"ring_nearer", c.ring_nearer},
                        {"dropped", c.dropped}};
    }
    if (i < r.bridge.joined_into.size() && r.bridge.joined_into[i] >= 0) {
      jo["bridge"] = {{"into", r.bridge.joined_into[i]},
                      {"gap_unmatched", round3(r.bridge.gap_unmatched[i])},
                      {"gap_farther", round3(r.bridge.gap_farther[i])},
                      {"gap_nearer", round3(r.bridge.gap_nearer[i])}};
    }
    obs.push_back(jo);
  }
  j["obstacles"] = obs;
  const auto& t = r.times;
  j["times_ms"] = {{"rectify", t.rectify_ms}, {"stereo", t.stereo_ms},     {"reproject", t.reproject_ms},
                   {"range", t.range_ms},     {"plane", t.plane_ms},       {"level", t.level_ms},      {"above", t.above_ms}, {"upright", t.upright_ms},
                   {"density", t.density_ms}, {"objects", t.objects_ms},   {"boxes", t.boxes_ms},
                   {"post_stereo", t.post_stereo_ms()}, {"total", t.total_ms()}};
  return j;
}

// ------------------------------------------------------------------------------------- drawing
void draw_birds_eye(cv::Mat& canvas, const cv::Rect& area, const surface::DetectionResult& r, double max_range_m,
                    double half_fov_rad) {
  cv::Mat roi = canvas(area);
  roi = roi * 0.35;
  const double s = area.height / max_range_m;
  auto to_px = [&](double lateral, double forward) {
    return cv::Point(static_cast<int>(area.width / 2.0 + lateral * s), static_cast<int>(area.height - forward * s));
  };
  for (double ring = 5; ring <= max_range_m + 1e-9; ring += 5) {
    cv::ellipse(roi, to_px(0, 0), cv::Size(static_cast<int>(ring * s), static_cast<int>(ring * s)), 0, 180, 360,
                cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
  }
  if (half_fov_rad > 0) {
    for (int sign : {-1, 1}) {
      cv::line(roi, to_px(0, 0),
               to_px(sign * max_range_m * std::sin(half_fov_rad), max_range_m * std::cos(half_fov_rad)),
               cv::Scalar(120, 120, 120), 1, cv::LINE_AA);
    }
  }
  for (std::size_t i = 0; i < r.obstacles.size(); ++i) {
    const auto& o = r.obstacles[i];
    const bool kept = i >= r.boxes.kept.size() || r.boxes.kept[i];
    const cv::Scalar colour = kept ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 160, 255);
    cv::rectangle(roi, to_px(o.min_plane.x(), o.min_plane.y()), to_px(o.max_plane.x(), o.max_plane.y()), colour,
                  cv::FILLED);
    const Eigen::Vector3d c = r.frame.to_plane(o.centre);
    cv::circle(roi, to_px(c.x(), c.y()), 2, cv::Scalar(255, 255, 255), cv::FILLED);
  }
  cv::rectangle(canvas, area, cv::Scalar(200, 200, 200), 1);
}

cv::Mat annotate(const cv::Mat& left, const surface::DetectionResult& r, const surface::StereoGeometry* geometry,
                 double max_range_m) {
  cv::Mat img;
  if (left.empty()) {
    img = cv::Mat(640, 640, CV_8UC3, cv::Scalar(40, 40, 40));
    draw_birds_eye(img, cv::Rect(0, 0, 640, 640), r, max_range_m, 0.0);
    return img;
  }
  if (left.channels() == 1) {
    cv::cvtColor(left, img, cv::COLOR_GRAY2BGR);
  } else {
    img = left.clone();
  }
  const double scale = img.cols / 1278.0;
  const int thick = std::max(1, static_cast<int>(std::lround(2 * scale)));
  double half_fov = 0;
  if (geometry) {
    // Horizon: the vanishing line of the water plane, l = K^-T n.
    const Eigen::Matrix3d k = geometry->p1.leftCols<3>();
    const Eigen::Vector3d l = k.inverse().transpose() * r.plane.normal();
    if (std::abs(l.y()) > 1e-12) {
      const double v0 = -l.z() / l.y(), v1 = -(l.x() * img.cols + l.z()) / l.y();
      cv::line(img, cv::Point2d(0, v0), cv::Point2d(img.cols, v1),
               r.plane.used_imu_fallback || r.plane.used_level_fallback ? cv::Scalar(0, 200, 255)
                                                                        : cv::Scalar(255, 200, 0),
               thick, cv::LINE_AA);
    }
    half_fov = std::atan(img.cols / 2.0 / geometry->focal_px());
    for (std::size_t i = 0; i < r.obstacles.size() && i < r.boxes.boxes.size(); ++i) {
      if (!r.boxes.kept[i]) continue;
      const auto& b = r.boxes.boxes[i];
      const cv::Scalar colour(0, 0, 255);
      cv::rectangle(img, cv::Rect2d(b.x, b.y, b.width, b.height), colour, thick, cv::LINE_AA);
      char text[32];
      std::snprintf(text, sizeof text, "%.1f m", r.obstacles[i].range_m);
      cv::putText(img, text, cv::Point2d(b.x, std::max(12.0, b.y - 4)), cv::FONT_HERSHEY_SIMPLEX, 0.5 * scale + 0.2,
                  colour, thick, cv::LINE_AA);
    }
  }
  const int inset = static_cast<int>(std::min(img.cols, img.rows) * 0.35);
  draw_birds_eye(img, cv::Rect(img.cols - inset - 8, 8, inset, inset), r, max_range_m, half_fov);
  return img;
}

// ------------------------------------------------------------------------------------- the command
struct Options {
  std::string sequence;
  std::string out;
  bool save_cloud = false;
  bool overwrite = false;
  bool quiet = false;
  bool no_video = false;
  bool score = false;
  std::string score_size = "largest";
  std::string score_box = "silhouette";
  int frames = -1;
  std::string scenario = "open";
  std::string cloud_axes = "camera";
  std::string imu_columns;
  std::string imu_units;
  std::vector<std::string> calibration;
  ConfigOptions config;
};

struct Summary {
  long frames = 0, skipped = 0, imu_missing = 0, imu_unreadable = 0, imu_fallbacks = 0, level_fallbacks = 0, obstacles = 0, boxes = 0;
  long dropped_nonfinite = 0, empty_clouds = 0;
  QuantileHistogram post_stereo_ms, stereo_ms, total_ms;  ///< medians in fixed memory, to 0.25 %
  // --score
  sim::ScoreTotals score;
  long scored_frames_without_truth = 0;
  long large_frames = 0, large_fragments = 0, large_matched = 0;  ///< piers and ships
};

const char* status_name(sim::TruthStatus s) {
  switch (s) {
    case sim::TruthStatus::kCounts: return "counts";
    case sim::TruthStatus::kTooFar: return "too_far";
    case sim::TruthStatus::kTooSmall: return "too_small";
    case sim::TruthStatus::kOccluded: return "occluded";
  }
  return "?";
}

json score_json(const sim::MaritimeFrameTruth& truth, const sim::FrameScore& s, const sim::ScoreOptions& so) {
  json obs = json::array();
  for (std::size_t g = 0; g < truth.obstacles.size(); ++g) {
    const auto& o = truth.obstacles[g];
    const auto& os = s.obstacles[g];
    const cv::Rect2d& b = sim::scored_box(o, so);  // the box matched (visible part or whole silhouette)
    obs.push_back({{"id", o.id},
                   {"kind", o.kind},
                   {"status", status_name(os.status)},
                   {"distance_m", round3(o.distance_m)},
                   {"visible_fraction", round3(o.visible_fraction)},
                   {"box_px", json::array({round3(b.x), round3(b.y), round3(b.width), round3(b.height)})},
                   {"matched", os.matched},
                   {"best_iou", round3(os.best_iou)},
                   {"fragments", os.fragments}});
  }
  return {{"tp", s.tp}, {"fp", s.fp}, {"fn", s.fn}, {"ignored_detections", s.ignored_detections},
          {"fp_on_distractors", s.fp_on_distractors}, {"detection_match", s.detection_match}, {"truth", obs}};
}


int run(const Options& opts) {
  surface::SurfaceConfig config = load_config<surface::SurfaceConfig>(opts.config);
  try {
    config.validate();
  } catch (const ConfigError& e) {
    throw UserError(kExitConfig, e.what());
  }
  io::ImuFormat imu_format;
  if (!opts.imu_columns.empty()) imu_format.columns = opts.imu_columns;
  if (!opts.imu_units.empty()) imu_format.units = opts.imu_units;
  try {
    imu_format.validate();
  } catch (const ConfigError& e) {
    throw UserError(kExitUsage, std::string("--imu-columns/--imu-units: ") + e.what());
  }

  // The three kinds of input.
  enum class Kind { kSynthetic, kStereo, kClouds } kind;
  std::unique_ptr<sim::MaritimeRenderer> renderer;
  std::optional<io::StereoSequence> stereo;
  std::optional<io::PointCloudSequence> clouds;
  std::optional<surface::StereoGeometry> geometry;
  int available = 0;
  const std::string& seq = opts.sequence;
  try {
    if (seq == "synthetic" || seq.rfind("synthetic:", 0) == 0) {
      kind = Kind::kSynthetic;
      sim::MaritimeSimConfig sim_config = sim::MaritimeSimConfig::scenario(opts.scenario);
      if (seq.size() > 10) {
        try {
          sim_config.seed = std::stoi(seq.substr(10));
        } catch (const std::exception&) {
          throw UserError(kExitUsage, "synthetic:SEED: '" + seq.substr(10) + "' is not an integer");
        }
      }
      sim_config.validate();
      const int n = opts.frames > 0 ? opts.frames : 100;
      renderer = std::make_unique<sim::MaritimeRenderer>(sim_config, n);
      geometry = geometry_from(io::rectification_for_rectified_input(renderer->calibration()));
      available = n;
    } else if (!opts.calibration.empty() || io::StereoSequence::has_calibration(seq)) {
      kind = Kind::kStereo;
      io::StereoSequenceOptions so;
      so.imu = imu_format;
      so.calibration_files = opts.calibration;
      stereo = io::StereoSequence::open(seq, so);
      geometry = geometry_from(stereo->rectification());
      available = stereo->size();
    } else if (io::PointCloudSequence::looks_like(seq)) {
      kind = Kind::kClouds;
      io::PointCloudSequenceOptions po;
      po.axes = io::parse_cloud_axes(opts.cloud_axes);
      po.imu = imu_format;
      clouds = io::PointCloudSequence::open(seq, po);
      available = clouds->size();
    } else {
      throw UserError(kExitInput, seq + ": not a stereo sequence (no calibration.yaml, no left.yaml + right.yaml), not a directory of point "
                                        "clouds (.pcd/.ply/.bin) and not synthetic[:seed]");
    }
  } catch (const io::CalibrationError& e) {
    throw UserError(kExitInput, e.what());
  } catch (const io::SequenceError& e) {
    throw UserError(kExitInput, e.what());
  } catch (const io::PointCloudError& e) {
    throw UserError(kExitInput, e.what());
  } catch (const ConfigError& e) {
    throw UserError(kExitConfig, e.what());
  }
  const int frames = opts.frames > 0 ? std::min(opts.frames, available) : available;

  std::unique_ptr<surface::SurfaceDetector> detector;
  try {
    detector = std::make_unique<surface::SurfaceDetector>(config, geometry);
  } catch (const ConfigError& e) {
    throw UserError(kExitConfig, e.what());
  } catch (const std::invalid_argument& e) {
    throw UserError(kExitInput, std::string("stereo geometry: ") + e.what());
  }

  // Outputs.
  // Files are written as *.partial.* and renamed when complete (output_files.hpp).
  std::optional<PartialTextFile> jsonl;
  std::ostream* out = &std::cout;
  std::optional<PartialVideo> video;
  const bool to_dir = !opts.out.empty();
  if (to_dir) {
    prepare_output_dir(opts.out, opts.overwrite);
    jsonl.emplace((fs::path(opts.out) / "detections.jsonl").string());
    out = &jsonl->stream();
    if (!opts.no_video) video.emplace((fs::path(opts.out) / "annotated.mp4").string(), 10.0);
    if (opts.save_cloud) fs::create_directories(fs::path(opts.out) / "clouds");
  } else if (opts.save_cloud) {
    throw UserError(kExitUsage, "--save-cloud needs -o OUT");
  }

  Summary sum;
  Progress progress("detect: frame", frames, !opts.quiet);
  for (int i = 0; i < frames; ++i) {
    cv::Mat left, right;
    std::optional<surface::ImuAttitude> imu;
    std::string name;
    long dropped = 0;
    bool imu_missing = false, imu_unreadable = false;
    std::string imu_error;
    surface::DetectionResult r;
    std::optional<sim::MaritimeFrameTruth> truth;
    try {
      if (kind == Kind::kSynthetic) {
        sim::MaritimeStereoFrame f = renderer->render(i);
        if (opts.score) truth = std::move(f.truth);
        left = f.left;
        right = f.right;
        imu = attitude(f.imu);
        name = io::frame_number(i);
        r = detector->detect_stereo(left, right, imu);
      } else if (kind == Kind::kStereo) {
        const io::StereoFrame f = stereo->read(i);
        left = f.left;
        right = f.right;
        imu = attitude(f.imu);
        imu_missing = !f.imu;
        imu_unreadable = f.imu_unreadable;
        imu_error = f.imu_error;
        name = io::frame_number(f.index);
        if (opts.score && !stereo->ground_truth_path(i).empty()) {
          truth = sim::read_maritime_truth(stereo->ground_truth_path(i));
        }
        r = detector->detect_stereo(left, right, imu);
      } else {
        const io::PointCloudFrame f = clouds->read(i);
        imu = attitude(f.imu);
        imu_missing = !f.imu;
        imu_unreadable = f.imu_unreadable;
        imu_error = f.imu_error;
        name = f.name;
        dropped = f.stats.dropped_nonfinite;
        if (f.cloud.empty()) ++sum.empty_clouds;
        r = detector->detect_cloud(f.cloud, imu);
      }
    } catch (const std::exception& e) {
      // Unreadable or inconsistent frame (truncated file, L/R size mismatch): skipped and counted.
      if (sum.skipped < 10) std::cerr << "\ntidewatch detect: frame " << i << " skipped: " << e.what() << "\n";
      ++sum.skipped;
      progress.update(i + 1);
      continue;
    }
    ++sum.frames;
    sum.imu_missing += imu_missing ? 1 : 0;
    if (imu_unreadable) {
      // Named as it happens (the first ten), so a wrong --imu-columns or a damaged file is seen early.
      if (sum.imu_unreadable < 10) {
        std::cerr << "\ntidewatch detect: frame " << i << ": IMU file unreadable, plane fitted without it: "
                  << imu_error << (sum.imu_unreadable == 9 ? " (further ones only counted)" : "") << "\n";
      }
      ++sum.imu_unreadable;
    }
    sum.imu_fallbacks += r.plane.used_imu_fallback ? 1 : 0;
    sum.level_fallbacks += r.plane.used_level_fallback ? 1 : 0;
    sum.obstacles += static_cast<long>(r.obstacles.size());
    for (bool k : r.boxes.kept) sum.boxes += k ? 1 : 0;
    sum.dropped_nonfinite += dropped;
    sum.post_stereo_ms.add(r.times.post_stereo_ms());
    sum.stereo_ms.add(r.times.rectify_ms + r.times.stereo_ms + r.times.reproject_ms);
    sum.total_ms.add(r.times.total_ms());
    json line = frame_json(i, name, r, dropped, imu_missing, imu_error);
    if (opts.score) {
      if (truth) {
        sim::ScoreOptions so;
        if (opts.score_size == "height") so.size_rule = sim::ScoreOptions::SizeRule::kHeightAboveWater;
        if (opts.score_box == "visible") so.truth_box = sim::ScoreOptions::TruthBox::kVisible;
        const sim::FrameScore fs = sim::score_frame(*truth, r.boxes.kept_rects(), so);
        sum.score.add(fs);
        for (std::size_t g = 0; g < truth->obstacles.size(); ++g) {
          const auto& kind_name = truth->obstacles[g].kind;
          if (kind_name != "pier" && kind_name != "ship") continue;
          ++sum.large_frames;
          sum.large_fragments += fs.obstacles[g].fragments;
          sum.large_matched += fs.obstacles[g].matched ? 1 : 0;
        }
        line["score"] = score_json(*truth, fs, so);
      } else {
        ++sum.scored_frames_without_truth;
      }
    }
    *out << line.dump() << "\n";
    if (to_dir) {
      if (opts.save_cloud) {
        try {
          io::write_ply((fs::path(opts.out) / "clouds" / (name + ".ply")).string(), r.above_water, true);
        } catch (const io::PointCloudError& e) {
          throw UserError(kExitOutput, e.what());
        }
      }
      if (video) {
        const cv::Mat frame = annotate(left, r, geometry ? &*geometry : nullptr, config.range.max_range_m);
        video->write(frame);
      }
    }
    progress.update(i + 1);
  }
  progress.finish();
  if (jsonl) {
    jsonl->stream().flush();
    if (!jsonl->stream()) throw UserError(kExitOutput, opts.out + "/detections.jsonl: write failed");
    jsonl->commit();
  }
  if (video) video->commit();
  std::fprintf(stderr,
               "detect: %ld frames (%ld skipped), %.2f obstacles/frame, %.2f boxes/frame; plane fallbacks: %ld IMU, "
               "%ld level; IMU missing on %ld frames (unreadable on %ld); %ld NaN/inf points dropped; %ld empty clouds\n"
               "detect: median ms/frame: stereo %.1f, after stereo %.2f, total %.1f (%.1f frames/s)\n",
               sum.frames, sum.skipped, sum.frames ? double(sum.obstacles) / sum.frames : 0.0,
               sum.frames ? double(sum.boxes) / sum.frames : 0.0, sum.imu_fallbacks, sum.level_fallbacks,
               sum.imu_missing, sum.imu_unreadable, sum.dropped_nonfinite, sum.empty_clouds, sum.stereo_ms.median(),
               sum.post_stereo_ms.median(), sum.total_ms.median(),
               sum.total_ms.median() > 0 ? 1000.0 / sum.total_ms.median() : 0.0);
  if (opts.score) {
    const auto& t = sum.score;
    std::fprintf(stderr,
                 "detect: score (IoU >= 0.5, within 20 m, larger than 20 cm, visible >= 50%%) over %ld frames: "
                 "TP %ld, FP %ld (%ld on reflections/glints), FN %ld, F = %.3f, recall %.3f, aFP = %.3f (%ld detections on "
                 "ignored obstacles)%s\n",
                 t.frames, t.tp, t.fp, t.fp_on_distractors, t.fn, t.f_score(), t.recall(), t.afp(), t.ignored_detections,
                 sum.scored_frames_without_truth > 0
                     ? (", " + std::to_string(sum.scored_frames_without_truth) + " frames without ground truth").c_str()
                     : "");
    if (sum.large_frames > 0) {
      std::fprintf(stderr, "detect: piers/ships: %ld obstacle-frames, %.2f boxes inside each, matched on %ld\n",
                   sum.large_frames, double(sum.large_fragments) / sum.large_frames, sum.large_matched);
    }
  }
  if (sum.frames == 0) throw UserError(kExitInput, "detect: no frame could be processed");
  return sum.skipped > 0 ? kExitPartial : kExitOk;
}

const bool kRegistered = register_command([](CLI::App& app) {
  auto* sub = app.add_subcommand("detect", "surface obstacle detection from stereo or point clouds (paper 002)");
  auto opts = std::make_shared<Options>();
  sub->add_option("sequence", opts->sequence,
                  "MODD2-layout stereo directory, directory of point clouds (pcd/ply/bin, optional imu/), or "
                  "synthetic[:seed]")
      ->required();
  sub->add_option("-o,--output", opts->out, "output directory (default: JSONL on stdout, no video)");
  sub->add_flag("--save-cloud", opts->save_cloud, "write the above-water cloud per frame to OUT/clouds/NAME.ply");
  sub->add_option("--frames", opts->frames, "process at most N frames (synthetic: default 100)")
      ->check(CLI::Range(1, 100000000));
  sub->add_flag("--overwrite", opts->overwrite, "allow a non-empty output directory");
  sub->add_flag("--no-video", opts->no_video, "do not write OUT/annotated.mp4");
  sub->add_flag("-q,--quiet", opts->quiet, "no progress line");
  sub->add_flag("--score", opts->score,
                "score the kept boxes against the ground truth (synthetic, or SEQUENCE/ground_truth/%08d.json): "
                "per-frame \"score\" in the JSONL, F and aFP on stderr");
  sub->add_option("--score-size", opts->score_size,
                  "--score: an obstacle counts when larger than 20 cm: 'largest' extent above water (default) or "
                  "'height' above water (the paper's epsilon)")
      ->check(CLI::IsMember({"largest", "height"}));
  sub->add_option("--score-box", opts->score_box,
                  "--score: the truth box a detection is matched against: 'silhouette' (the obstacle's whole "
                  "outline, parts hidden by nearer obstacles included; default) or 'visible' (the pixels where it "
                  "is the nearest surface)")
      ->check(CLI::IsMember({"silhouette", "visible"}));
  sub->add_option("--scenario", opts->scenario, "synthetic: scenario preset")
      ->check(CLI::IsMember(sim::MaritimeSimConfig::scenario_names()));
  sub->add_option("--cloud-axes", opts->cloud_axes,
                  "point-cloud axes: camera (x right, y down, z forward) or flu (x forward, y left, z up; KITTI)")
      ->check(CLI::IsMember({"camera", "flu"}));
  sub->add_option("--imu-columns", opts->imu_columns, "IMU file columns, e.g. roll,pitch,yaw or time,roll,pitch");
  sub->add_option("--calibration", opts->calibration,
                  "stereo calibration: one OpenCV file (M1 D1 M2 D2 R T imageSize) or the ROS pair LEFT.yaml,RIGHT.yaml "
                  "(default: SEQUENCE/calibration.yaml, else SEQUENCE/left.yaml + right.yaml)")
      ->delimiter(',')
      ->expected(1, 2);
  sub->add_option("--imu-units", opts->imu_units, "IMU angle units: deg or rad")->check(CLI::IsMember({"deg", "rad"}));
  opts->config.add_to(*sub);
  return [opts]() { return run(*opts); };
});

}  // namespace
}  // namespace tidewatch::cli
