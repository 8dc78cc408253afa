// `tidewatch avoid INPUT`: monocular obstacle avoidance on a stream, with the UDCP pipeline of paper 000
// (default) or the superpixel baseline it compares against (`--method superpixel --model FILE`).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <optional>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "inputs.hpp"
#include "interrupt.hpp"
#include "methods.hpp"
#include "output_files.hpp"
#include "tidewatch/baseline/water_model.hpp"
#include "tidewatch/core/quantile_histogram.hpp"
#include "tidewatch/link/udp.hpp"
#include "tidewatch/link/vehicle_link.hpp"

namespace tidewatch::cli {
namespace {

struct AvoidOptions {
  std::string input;
  std::string out = "out/avoid";
  std::string method = "udcp";
  std::string model;
  std::string baseline_config;
  std::string mavlink;
  bool rc_override = false;
  ConfigOptions config;
  bool save_depth = false;
  bool no_video = false;
  bool overwrite = false;
  bool quiet = false;
  bool independent = false;
  int frames = 0;
};


std::unique_ptr<AvoidMethod> make_method(const AvoidOptions& o) {
  const auto config = load_config<underwater::UnderwaterConfig>(o.config);
  try {
    if (o.method == "udcp") return make_udcp_method(config);
    if (o.model.empty()) throw UserError(kExitUsage, "avoid --method superpixel needs --model FILE (see `tidewatch baseline train`)");
    baseline::SuperpixelConfig sp;
    ParamList list = describe(sp);
    ConfigOptions{o.baseline_config, {}, {}}.apply(list);
    return make_superpixel_method(sp, baseline::load_model(o.model), config);
  } catch (const ConfigError& e) {
    throw UserError(kExitConfig, e.what());
  } catch (const baseline::ModelError& e) {
    throw UserError(kExitInput, e.what());
  }
}

int run_avoid(const AvoidOptions& o) {
  auto method = make_method(o);
  // The vehicle link sends HEARTBEAT at 1 Hz and one MANUAL_CONTROL per frame; sends never block.
  std::optional<link::VehicleLink> vehicle;
  if (!o.mavlink.empty()) {
    link::VehicleLinkOptions lo;
    lo.rc_override = o.rc_override;
    try {
      vehicle.emplace(link::VehicleLink::open_udp(o.mavlink, lo));
    } catch (const link::LinkError& e) {
      throw UserError(kExitUsage, std::string("--mavlink: ") + e.what());
    }
  }
  const auto link_start = std::chrono::steady_clock::now();
  const auto link_now = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - link_start).count(); };
  if (vehicle) vehicle->send_neutral(link_now(), link::CommandTrust::kNoFrame);  // stopped until the first frame
  // However the run ends (the stream's end, an interrupt, an error), the link ends with the final neutral
  // command (stop_neutral: sent final_neutral_copies times, nothing after it; a second call sends nothing).
  struct NeutralOnExit {
    std::optional<link::VehicleLink>& vehicle;
    std::function<double()> now;
    ~NeutralOnExit() {
      if (!vehicle) return;
      try {
        vehicle->stop_neutral(now());
      } catch (...) {
      }
    }
  } neutral_on_exit{vehicle, link_now};
  auto source = open_input(o.input, o.frames);
  prepare_output_dir(o.out, o.overwrite);
  install_interrupt_handlers();
  namespace fs = std::filesystem;
  PartialTextFile jsonl((fs::path(o.out) / "frames.jsonl").string());
  PartialVideo video((fs::path(o.out) / "annotated.mp4").string(), 30.0);

  const long total = o.frames > 0 ? (source->size_hint() > 0 ? std::min<long>(o.frames, source->size_hint()) : o.frames)
                                  : source->size_hint();
  Progress progress("avoid", total, !o.quiet);
  long done = 0, processed = 0, valid = 0, fallback = 0, neutral = 0;
  // Medians in fixed memory (a camera stream never ends): to 0.25 %.
  QuantileHistogram total_ms;
  std::map<std::string, QuantileHistogram> stage_ms;
  io::Frame frame;
  while ((o.frames <= 0 || done < o.frames) && !interrupt_requested() && source->read(frame)) {
    if (o.independent) method->reset();
    const auto result = method->process(frame.bgr, frame.index, frame.time_s, !o.no_video);
    ++done;
    processed += result.processed;
    valid += result.control.source == EscapeSource::kRoi;
    neutral += result.control.source == EscapeSource::kNeutral;
    fallback += result.control.source == EscapeSource::kUpwardFallback;
    total_ms.add(result.total_ms);
    for (const auto& [k, v] : result.json["times_ms"].items()) {
      if (v.is_number()) stage_ms[k].add(v.get<double>());
    }
    if (vehicle) {
      vehicle->poll();
      vehicle->send_control(link_now(), result.control);  // neutral when the output cannot be trusted
    }
    jsonl.write_line(result.json.dump());
    if (!o.no_video) video.write(result.view);
    if (o.save_depth && !result.depth.empty()) {
      cv::Mat depth;
      cv::resize(result.depth, depth, frame.bgr.size(), 0, 0, cv::INTER_LINEAR);
      char name[32];
      std::snprintf(name, sizeof name, "%06d", frame.index);
      const std::string stem = source->is_image_set() ? frame.stem : name;
      write_image_atomic((fs::path(o.out) / (stem + "_depth.tiff")).string(), depth);
    }
    progress.update(done);
  }
  progress.finish();
  if (vehicle) vehicle->stop_neutral(link_now());  // the stream ended or was interrupted: stop
  video.finish();
  jsonl.finish();
  video.commit();
  jsonl.commit();

  const double wall_s = progress.elapsed_s();
  nlohmann::json summary;
  summary["command"] = invoked_command_line();
  summary["input"] = source->name();
  summary["method"] = method->name();
  summary["frames"] = done;
  summary["interrupted"] = interrupt_requested();
  summary["processed"] = processed;
  summary["valid_escape"] = valid;
  summary["upward_fallback"] = fallback;
  summary["neutral"] = neutral;
  summary["skipped"] = source->skipped();
  summary["problems"] = source->problems();
  summary["wall_s"] = wall_s;
  summary["frames_per_s"] = wall_s > 0 ? done / wall_s : 0.0;
  summary["pipeline_ms_median"] = total_ms.median();
  for (const auto& [k, v] : stage_ms) summary["stage_ms_median"][k] = v.median();
  if (vehicle) {
    const auto& ls = vehicle->stats();
    summary["mavlink"] = {{"endpoint", o.mavlink},
                          {"heartbeats_sent", ls.heartbeats_sent},
                          {"manual_control_sent", ls.manual_control_sent},
                          {"rc_override_sent", ls.rc_override_sent},
                          {"neutral_commands", ls.neutral_commands},
                          {"dropped_would_block", ls.dropped_would_block},
                          {"send_errors", ls.send_errors},
                          {"vehicle_heartbeats", ls.vehicle_heartbeats}};
  }
  write_file_atomic((fs::path(o.out) / "summary.json").string(), summary.dump(2) + "\n");

  std::fprintf(stderr,
               "avoid (%s): %ld frames from %s: %ld valid escape, %ld upward fallback, %ld neutral; %d skipped\n"
               "avoid: per-frame median %.3f ms; %.1f frames/s end to end (incl. decoding and video); wrote %s%s\n",
               method->name().c_str(), done, source->name().c_str(), valid, fallback, neutral, source->skipped(),
               total_ms.median(), wall_s > 0 ? done / wall_s : 0.0, o.out.c_str(),
               interrupt_requested() ? " (interrupted)" : "");
  for (const auto& p : source->problems()) std::fprintf(stderr, "avoid: skipped: %s\n", p.c_str());
  if (interrupt_requested()) return interrupted_exit_code();
  if (done == 0) throw UserError(kExitInput, source->name() + ": no frame could be read");
  return source->skipped() > 0 ? kExitPartial : kExitOk;
}

const bool kConfigRegistered = register_config_of<underwater::UnderwaterConfig>(
    "underwater", "the underwater monocular pipeline of paper 000 (`tidewatch avoid`)");

const bool kRegistered = register_command([](CLI::App& app) {
  auto* sub = app.add_subcommand("avoid", "monocular obstacle avoidance (paper 000) on a video, images, camera or synthetic stream");
  auto o = std::make_shared<AvoidOptions>();
  sub->add_option("input", o->input,
                  "video file, image, folder or glob of images, cam:N, synthetic[:seed], or tcp:HOST:PORT (tidewatch sim vehicle)")
      ->required();
  sub->add_option("-o,--out", o->out, "output directory (frames.jsonl, annotated.mp4, summary.json)");
  o->config.add_to(*sub);
  sub->add_option("--method", o->method, "udcp (paper 000, default) or superpixel (the baseline [12])")
      ->check(CLI::IsMember({"udcp", "superpixel"}));
  sub->add_option("--model", o->model, "water model of the superpixel baseline (tidewatch baseline train)");
  sub->add_option("--baseline-config", o->baseline_config, "YAML config of the superpixel baseline");
  sub->add_option("--mavlink", o->mavlink, "send the setpoints to a vehicle: udp:HOST:PORT (MAVLink 2, ArduSub MANUAL_CONTROL)");
  sub->add_flag("--rc-override", o->rc_override, "with --mavlink, also send RC_CHANNELS_OVERRIDE");
  sub->add_flag("--save-depth", o->save_depth, "write the relative depth D per frame as float32 TIFF (udcp)");
  sub->add_option("--frames", o->frames, "stop after N frames (bounds endless inputs); 0, the default, means no limit")->check(CLI::NonNegativeNumber);
  sub->add_flag("--independent", o->independent, "frames are unrelated photographs: no stable averaging across them");
  sub->add_flag("--no-video", o->no_video, "do not write annotated.mp4");
  sub->add_flag("--overwrite", o->overwrite, "replace a non-empty output directory");
  sub->add_flag("-q,--quiet", o->quiet, "no progress line");
  return [o]() { return run_avoid(*o); };
});

}  // namespace
}  // namespace tidewatch::cli
