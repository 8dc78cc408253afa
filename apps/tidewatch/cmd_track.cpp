// `tidewatch track SEQUENCE [-c FILE] [--set k=v]... [-o OUT] [--frames N] [--overwrite] [--no-video] [-q]`:
// the stereo obstacle detector of paper 002 followed by the tracker (sections 3.3-3.4) on a MODD2-layout
// stereo directory. Writes OUT/tracks.jsonl (one line per frame) and OUT/annotated.mp4 (confirmed tracks
// with ids, distances and short trails); without -o the JSONL goes to stdout. Keys: surface.*, tracking.*
// (see `tidewatch config --dump track`).
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>

#include "cli.hpp"
#include "output_files.hpp"
#include "tidewatch/eval/surface_tracking_config.hpp"
#include "tidewatch/io/stereo_sequence.hpp"
#include "tidewatch/surface/detector.hpp"
#include "tidewatch/tracking/from_surface.hpp"
#include "tidewatch/tracking/tracker.hpp"

namespace tidewatch::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const bool kConfigRegistered =
    register_config_of<eval::SurfaceTrackingConfig>("track", "detection, tracking and evaluation together (`tidewatch track`, `tidewatch eval`)");

surface::StereoGeometry geometry_from(const io::Rectification& r) {
  // The sequence / the renderer hand over rectified images: no maps here.
  return surface::rectified_stereo_geometry(r.image_size, r.Q, r.P1);
}

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json track_json(const tracking::Track& t) {
  json j = {{"id", t.id},
            {"state", tracking::to_string(t.state)},
            {"centre_m", vec(t.centre_m)},
            {"min_m", vec(t.min_m)},
            {"max_m", vec(t.max_m)},
            {"range_m", t.range_m},
            {"box_px", json::array({t.box_px.x, t.box_px.y, t.box_px.width, t.box_px.height})},
            {"fingerprint", t.fingerprint.bins},
            {"age", t.age_frames},
            {"hits", t.hits},
            {"misses", t.misses},
            {"detection", t.detection_index}};
  if (t.has_velocity) j["velocity_mps"] = vec(t.velocity_mps);
  return j;
}

cv::Scalar id_colour(int id) {
  // Well-spread hues from the golden angle; bright enough on water.
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((id * 137) % 180, 220, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

struct Trails {
  static constexpr std::size_t kLength = 12;  ///< frames of trail drawn per track
  std::map<int, std::deque<cv::Point2d>> points;
  void update(const std::vector<tracking::Track>& tracks) {
    std::map<int, std::deque<cv::Point2d>> next;
    for (const tracking::Track& t : tracks) {
      if (t.state != tracking::TrackState::Tracked) continue;
      auto& d = next[t.id];
      auto it = points.find(t.id);
      if (it != points.end()) d = it->second;
      d.emplace_back(t.box_px.x + t.box_px.width / 2.0, t.box_px.y + t.box_px.height);
      while (d.size() > kLength) d.pop_front();
    }
    for (const tracking::Track& t : tracks) {  // lost tracks keep their trail while they live
      if (t.state == tracking::TrackState::Lost && points.count(t.id)) next[t.id] = points[t.id];
    }
    points = std::move(next);
  }
};

cv::Mat annotate(const cv::Mat& left, const tracking::TrackerStepResult& step, const Trails& trails) {
  cv::Mat img;
  if (left.channels() == 1) {
    cv::cvtColor(left, img, cv::COLOR_GRAY2BGR);
  } else {
    img = left.clone();
  }
  const double scale = img.cols / 1278.0;
  const int thick = std::max(1, static_cast<int>(std::lround(2 * scale)));
  for (const auto& [id, pts] : trails.points) {
    for (std::size_t k = 1; k < pts.size(); ++k) cv::line(img, pts[k - 1], pts[k], id_colour(id), thick, cv::LINE_AA);
  }
  int confirmed = 0;
  for (const tracking::Track& t : step.tracks) {
    if (t.box_px.area() <= 0.0) continue;
    if (t.state == tracking::TrackState::Potential) {
      cv::rectangle(img, t.box_px, cv::Scalar(160, 160, 160), 1, cv::LINE_AA);
      continue;
    }
    const bool lost = t.state == tracking::TrackState::Lost;
    confirmed += lost ? 0 : 1;
    cv::rectangle(img, t.box_px, id_colour(t.id), lost ? 1 : thick, cv::LINE_AA);
    char text[48];
    std::snprintf(text, sizeof text, "#%d %.1f m%s", t.id, t.range_m, lost ? " (lost)" : "");
    cv::putText(img, text, cv::Point2d(t.box_px.x, std::max(12.0, t.box_px.y - 4)), cv::FONT_HERSHEY_SIMPLEX,
                0.5 * scale + 0.2, id_colour(t.id), thick, cv::LINE_AA);
  }
  char header[96];
  std::snprintf(header, sizeof header, "frame %d  tracked %d  potential/lost %d", step.frame_index, confirmed,
                static_cast<int>(step.tracks.size()) - confirmed);
  cv::putText(img, header, cv::Point(8, static_cast<int>(24 * scale + 12)), cv::FONT_HERSHEY_SIMPLEX,
              0.6 * scale + 0.25, cv::Scalar(255, 255, 255), thick, cv::LINE_AA);
  return img;
}

struct Options {
  std::string sequence;
  std::string out;
  bool overwrite = false;
  bool quiet = false;
  bool no_video = false;
  int frames = -1;
  ConfigOptions config;
};

int run(const Options& opts) {
  eval::SurfaceTrackingConfig config = load_config<eval::SurfaceTrackingConfig>(opts.config);
  try {
    config.validate();
  } catch (const ConfigError& e) {
    throw UserError(kExitConfig, e.what());
  }
  std::optional<io::StereoSequence> seq;
  try {
    seq = io::StereoSequence::open(opts.sequence);
  } catch (const std::exception& e) {
    throw UserError(kExitInput, e.what());
  }
  const surface::StereoGeometry geometry = geometry_from(seq->rectification());
  std::unique_ptr<surface::SurfaceDetector> detector;
  std::unique_ptr<tracking::Tracker> tracker;
  try {
    detector = std::make_unique<surface::SurfaceDetector>(config.surface, geometry);
    tracker = std::make_unique<tracking::Tracker>(config.tracking);
  } catch (const ConfigError& e) {
    throw UserError(kExitConfig, e.what());
  }
  const int frames = opts.frames > 0 ? std::min(opts.frames, seq->size()) : seq->size();

  // Files are written as *.partial.* and renamed when complete (output_files.hpp).
  std::optional<PartialTextFile> jsonl;
  std::ostream* out = &std::cout;
  std::optional<PartialVideo> video;
  const bool to_dir = !opts.out.empty();
  if (to_dir) {
    prepare_output_dir(opts.out, opts.overwrite);
    jsonl.emplace((fs::path(opts.out) / "tracks.jsonl").string());
    out = &jsonl->stream();
    if (!opts.no_video) video.emplace((fs::path(opts.out) / "annotated.mp4").string(), 10.0);
  }

  Trails trails;
  long skipped = 0, detections = 0, confirmed = 0;
  std::vector<int> all_ids;
  Progress progress("track: frame", frames, !opts.quiet);
  for (int i = 0; i < frames; ++i) {
    io::StereoFrame f;
    surface::DetectionResult r;
    try {
      f = seq->read(i);
      std::optional<surface::ImuAttitude> imu;
      if (f.imu) imu = surface::ImuAttitude{f.imu->roll_rad, f.imu->pitch_rad, f.imu->has_yaw ? f.imu->yaw_rad : 0.0};
      r = detector->detect_stereo(f.left, f.right, imu);
    } catch (const std::exception& e) {
      if (skipped < 10) std::cerr << "\ntidewatch track: frame " << i << " skipped: " << e.what() << "\n";
      ++skipped;
      progress.update(i + 1);
      continue;
    }
    tracking::FrameInput input;
    input.detections = tracking::detections_from_surface(r);
    if (f.imu && f.imu->has_yaw) input.yaw_rad = f.imu->yaw_rad;
    const tracking::TrackerStepResult step = tracker->step(input);
    detections += static_cast<long>(input.detections.size());
    json j = {{"frame", i}, {"name", io::frame_number(f.index)}, {"detections", input.detections.size()}};
    json tracks = json::array();
    for (const tracking::Track& t : step.tracks) {
      tracks.push_back(track_json(t));
      if (t.state == tracking::TrackState::Tracked) ++confirmed;
    }
    j["tracks"] = tracks;
    j["dropped_ids"] = step.dropped_ids;
    *out << j.dump() << "\n";
    if (video) {
      trails.update(step.tracks);
      const cv::Mat frame = annotate(f.left, step, trails);
      video->write(frame);
    }
    progress.update(i + 1);
  }
  progress.finish();
  if (jsonl) {
    jsonl->stream().flush();
    if (!jsonl->stream()) throw UserError(kExitOutput, opts.out + "/tracks.jsonl: write failed");
    jsonl->commit();
  }
  if (video) video->commit();
  const long done = frames - skipped;
  std::fprintf(stderr, "track: %ld frames (%ld skipped), %.2f detections/frame, %.2f tracked/frame, %d ids\n", done,
               skipped, done ? double(detections) / done : 0.0, done ? double(confirmed) / done : 0.0,
               tracker->next_id() - 1);
  if (done == 0) throw UserError(kExitInput, "track: no frame could be processed");
  return skipped > 0 ? kExitPartial : kExitOk;
}

const bool kRegistered = register_command([](CLI::App& app) {
  auto* sub = app.add_subcommand("track", "surface obstacle detection + depth-fingerprint tracking (paper 002)");
  auto opts = std::make_shared<Options>();
  sub->add_option("sequence", opts->sequence, "MODD2-layout stereo directory (calibration.yaml, frames*/, imu/)")
      ->required();
  sub->add_option("-o,--output", opts->out, "output directory (default: JSONL on stdout, no video)");
  sub->add_option("--frames", opts->frames, "process at most N frames")->check(CLI::Range(1, 100000000));
  sub->add_flag("--overwrite", opts->overwrite, "allow a non-empty output directory");
  sub->add_flag("--no-video", opts->no_video, "do not write OUT/annotated.mp4");
  sub->add_flag("-q,--quiet", opts->quiet, "no progress line");
  opts->config.add_to(*sub);
  return [opts]() { return run(*opts); };
});

}  // namespace
}  // namespace tidewatch::cli
