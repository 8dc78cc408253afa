// `tidewatch avoid INPUT`: the monocular UDCP obstacle-avoidance pipeline (paper 000) on a stream.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "inputs.hpp"
#include "output_files.hpp"
#include "tidewatch/underwater/pipeline.hpp"
#include "tidewatch/underwater/result_json.hpp"
#include "tidewatch/viz/underwater_view.hpp"

namespace tidewatch::cli {
namespace {

struct AvoidOptions {
  std::string input;
  std::string out = "out/avoid";
  ConfigOptions config;
  bool save_depth = false;
  bool no_video = false;
  bool overwrite = false;
  bool quiet = false;
  int frames = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

int run_avoid(const AvoidOptions& o) {
  const auto config = load_config<underwater::UnderwaterConfig>(o.config);
  std::unique_ptr<underwater::UnderwaterPipeline> pipeline;
  try {
    pipeline = std::make_unique<underwater::UnderwaterPipeline>(config, underwater::PipelineRunOptions{});
  } catch (const ConfigError& e) {
    throw UserError(kExitConfig, e.what());
  }
  auto source = open_input(o.input, o.frames);
  prepare_output_dir(o.out, o.overwrite);
  namespace fs = std::filesystem;
  PartialTextFile jsonl((fs::path(o.out) / "frames.jsonl").string());
  PartialVideo video((fs::path(o.out) / "annotated.mp4").string(), 30.0);

  const long total = o.frames > 0 ? (source->size_hint() > 0 ? std::min<long>(o.frames, source->size_hint()) : o.frames)
                                  : source->size_hint();
  Progress progress("avoid", total, !o.quiet);
  long done = 0, processed = 0, valid = 0, fallback = 0, neutral = 0;
  std::vector<double> total_ms;
  std::map<std::string, std::vector<double>> stage_ms;
  io::Frame frame;
  while ((o.frames <= 0 || done < o.frames) && source->read(frame)) {
    const auto result = pipeline->process(frame.bgr, frame.index, frame.time_s);
    ++done;
    processed += result.processed;
    valid += result.valid_escape();
    neutral += result.control.source == underwater::EscapeSource::kNeutral;
    fallback += result.control.source == underwater::EscapeSource::kUpwardFallback;
    total_ms.push_back(result.times.total_ms);
    const nlohmann::json j = underwater::to_json(result);
    for (const auto& [k, v] : j["times_ms"].items()) {
      if (v.is_number()) stage_ms[k].push_back(v.get<double>());
    }
    jsonl.write_line(j.dump());
    if (!o.no_video) video.write(viz::render_underwater_view(result));
    if (o.save_depth && !result.depth.empty()) {
      cv::Mat depth;
      cv::resize(result.depth, depth, frame.bgr.size(), 0, 0, cv::INTER_LINEAR);
      char name[32];
      std::snprintf(name, sizeof name, "%06d", frame.index);
      const std::string stem = source->is_image_set() ? frame.stem : name;
      const std::string path = (fs::path(o.out) / (stem + "_depth.tiff")).string();
      if (!cv::imwrite(path, depth)) throw UserError(kExitOutput, path + ": cannot write depth TIFF");
    }
    progress.update(done);
  }
  progress.finish();
  jsonl.commit();
  video.commit();

  const double wall_s = progress.elapsed_s();
  nlohmann::json summary;
  summary["input"] = source->name();
  summary["frames"] = done;
  summary["processed"] = processed;
  summary["valid_escape"] = valid;
  summary["upward_fallback"] = fallback;
  summary["neutral"] = neutral;
  summary["skipped"] = source->skipped();
  summary["problems"] = source->problems();
  summary["wall_s"] = wall_s;
  summary["frames_per_s"] = wall_s > 0 ? done / wall_s : 0.0;
  summary["pipeline_ms_median"] = median(total_ms);
  for (const auto& [k, v] : stage_ms) summary["stage_ms_median"][k] = median(v);
  write_file_atomic((fs::path(o.out) / "summary.json").string(), summary.dump(2) + "\n");

  std::fprintf(stderr,
               "avoid: %ld frames from %s: %ld valid escape, %ld upward fallback, %ld neutral; %d skipped\n"
               "avoid: pipeline median %.3f ms/frame; %.1f frames/s end to end (incl. decoding and video); wrote %s\n",
               done, source->name().c_str(), valid, fallback, neutral, source->skipped(), median(total_ms),
               wall_s > 0 ? done / wall_s : 0.0, o.out.c_str());
  for (const auto& p : source->problems()) std::fprintf(stderr, "avoid: skipped: %s\n", p.c_str());
  if (done == 0) throw UserError(kExitInput, source->name() + ": no frame could be read");
  return source->skipped() > 0 ? kExitPartial : kExitOk;
}

const bool kRegistered = register_command([](CLI::App& app) {
  auto* sub = app.add_subcommand("avoid", "monocular UDCP obstacle avoidance (paper 000) on a video, images, camera or synthetic stream");
  auto o = std::make_shared<AvoidOptions>();
  sub->add_option("input", o->input,
                  "video file, image, folder or glob of images, cam:N, or synthetic[:seed]")
      ->required();
  sub->add_option("-o,--out", o->out, "output directory (frames.jsonl, annotated.mp4, summary.json)");
  o->config.add_to(*sub);
  sub->add_flag("--save-depth", o->save_depth, "write the relative depth D per frame as float32 TIFF");
  sub->add_option("--frames", o->frames, "stop after N frames (required bound for endless inputs)")->check(CLI::NonNegativeNumber);
  sub->add_flag("--no-video", o->no_video, "do not write annotated.mp4");
  sub->add_flag("--overwrite", o->overwrite, "replace a non-empty output directory");
  sub->add_flag("-q,--quiet", o->quiet, "no progress line");
  return [o]() { return run_avoid(*o); };
});

}  // namespace
}  // namespace tidewatch::cli
