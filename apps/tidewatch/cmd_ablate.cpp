// `tidewatch ablate --seeds A-B [--scenario S] [--frames N] [--variant NAME:key=v,key=v]... [-c/--set/--preset]
//                  [-o FILE.json]`: the surface detector under several configurations on the same rendered
// synthetic frames, scored against their ground truth (as `detect --score`). Each frame is rendered and
// matched (StereoBM) once; every variant runs the stages after stereo on that result with its own detector,
// so the variants differ only in what they change. Prints a markdown table (TP, FP, FN, F, aFP, median ms
// after stereo per variant); -o writes the totals per variant and per seed as JSON.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli.hpp"
#include "tidewatch/io/stereo_calibration.hpp"
#include "tidewatch/sim/maritime_config.hpp"
#include "tidewatch/sim/maritime_renderer.hpp"
#include "tidewatch/sim/maritime_score.hpp"
#include "tidewatch/surface/config.hpp"
#include "tidewatch/surface/detector.hpp"

namespace tidewatch::cli {
namespace {

using nlohmann::json;

struct Options {
  std::string seeds = "1";
  std::string scenario = "open";
  int frames = 20;
  std::vector<std::string> variants;  ///< "name:key=v,key=v" (the base config is always the first, "base")
  std::string out;
  bool quiet = false;
  ConfigOptions config;
};

struct Variant {
  std::string name;
  std::vector<std::string> assignments;
  surface::SurfaceConfig config;
  sim::ScoreTotals totals;
  std::vector<double> post_stereo_ms;
  json per_seed = json::array();
};

std::pair<int, int> parse_seeds(const std::string& text) {
  const auto dash = text.find('-');
  try {
    if (dash == std::string::npos) {
      const int s = std::stoi(text);
      return {s, s};
    }
    return {std::stoi(text.substr(0, dash)), std::stoi(text.substr(dash + 1))};
  } catch (const std::exception&) {
    throw UserError(kExitUsage, "--seeds: expected A or A-B, got '" + text + "'");
  }
}

Variant parse_variant(const std::string& spec, const ConfigOptions& base) {
  Variant v;
  const auto colon = spec.find(':');
  v.name = spec.substr(0, colon);
  if (v.name.empty()) throw UserError(kExitUsage, "--variant: expected NAME:key=v,key=v, got '" + spec + "'");
  ConfigOptions options = base;
  if (colon != std::string::npos) {
    std::stringstream ss(spec.substr(colon + 1));
    std::string a;
    while (std::getline(ss, a, ',')) {
      if (a.empty()) continue;
      v.assignments.push_back(a);
      options.sets.push_back(a);
    }
  }
  v.config = load_config<surface::SurfaceConfig>(options);
  try {
    v.config.validate();
  } catch (const ConfigError& e) {
    throw UserError(kExitConfig, "--variant " + v.name + ": " + e.what());
  }
  return v;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

json totals_json(const sim::ScoreTotals& t) {
  return {{"frames", t.frames}, {"tp", t.tp}, {"fp", t.fp}, {"fn", t.fn}, {"f", t.f_score()}, {"afp", t.afp()}};
}

int run(const Options& opts) {
  const auto [first_seed, last_seed] = parse_seeds(opts.seeds);
  if (last_seed < first_seed) throw UserError(kExitUsage, "--seeds: the range is empty");
  std::vector<Variant> variants;
  variants.push_back(parse_variant("base", opts.config));
  for (const std::string& spec : opts.variants) variants.push_back(parse_variant(spec, opts.config));
  const surface::StereoOptions stereo_options = variants[0].config.stereo_options();

  Progress progress("ablate: seed", last_seed - first_seed + 1, !opts.quiet);
  for (int seed = first_seed; seed <= last_seed; ++seed) {
    sim::MaritimeSimConfig sim_config = sim::MaritimeSimConfig::scenario(opts.scenario);
    sim_config.seed = seed;
    const sim::MaritimeRenderer renderer(sim_config, opts.frames);
    const io::Rectification rect = io::rectification_for_rectified_input(renderer.calibration());
    const surface::StereoGeometry geometry = surface::rectified_stereo_geometry(rect.image_size, rect.Q, rect.P1);
    surface::StereoCloud stereo(stereo_options, geometry);
    std::vector<std::unique_ptr<surface::SurfaceDetector>> detectors;
    std::vector<sim::ScoreTotals> seed_totals(variants.size());
    for (const Variant& v : variants) detectors.push_back(std::make_unique<surface::SurfaceDetector>(v.config, geometry));
    for (int i = 0; i < opts.frames; ++i) {
      const sim::MaritimeStereoFrame f = renderer.render(i);
      const surface::StereoCloudResult cloud = stereo.compute(f.left, f.right);
      const std::optional<surface::ImuAttitude> imu =
          surface::ImuAttitude{f.imu.roll_rad, f.imu.pitch_rad, f.imu.has_yaw ? f.imu.yaw_rad : 0.0};
      for (std::size_t k = 0; k < variants.size(); ++k) {
        const surface::DetectionResult r = detectors[k]->detect_stereo_result(cloud, imu, f.left);
        const sim::FrameScore s = sim::score_frame(f.truth, r.boxes.kept_rects(), sim::ScoreOptions{});
        variants[k].totals.add(s);
        seed_totals[k].add(s);
        variants[k].post_stereo_ms.push_back(r.times.post_stereo_ms());
      }
    }
    for (std::size_t k = 0; k < variants.size(); ++k) {
      json j = totals_json(seed_totals[k]);
      j["seed"] = seed;
      variants[k].per_seed.push_back(j);
    }
    progress.update(seed - first_seed + 1);
  }
  progress.finish();

  const sim::ScoreTotals& base = variants[0].totals;
  std::printf("scenario %s, seeds %d-%d, %d frames each\n\n", opts.scenario.c_str(), first_seed, last_seed, opts.frames);
  std::printf("| variant | TP | FP | FN | F | dF | aFP | ms after stereo |\n|---|---|---|---|---|---|---|---|\n");
  json out = json::array();
  for (const Variant& v : variants) {
    const sim::ScoreTotals& t = v.totals;
    std::printf("| %s | %ld | %ld | %ld | %.4f | %+.4f | %.3f | %.2f |\n", v.name.c_str(), t.tp, t.fp, t.fn, t.f_score(),
                t.f_score() - base.f_score(), t.afp(), median(v.post_stereo_ms));
    json j = totals_json(t);
    j["name"] = v.name;
    j["assignments"] = v.assignments;
    j["median_post_stereo_ms"] = median(v.post_stereo_ms);
    j["per_seed"] = v.per_seed;
    out.push_back(j);
  }
  if (!opts.out.empty()) {
    std::ofstream f(opts.out);
    f << json{{"scenario", opts.scenario}, {"seeds", {first_seed, last_seed}}, {"frames", opts.frames},
              {"base", opts.config.sets}, {"variants", out}}
             .dump(1)
      << "\n";
    if (!f) throw UserError(kExitOutput, opts.out + ": write failed");
  }
  return kExitOk;
}

const bool kRegistered = register_command([](CLI::App& app) {
  auto* sub = app.add_subcommand("ablate", "the surface detector under several configs on the same synthetic frames, scored");
  auto opts = std::make_shared<Options>();
  sub->add_option("--seeds", opts->seeds, "synthetic seeds: A or A-B")->required();
  sub->add_option("--scenario", opts->scenario, "synthetic scenario")
      ->check(CLI::IsMember(sim::MaritimeSimConfig::scenario_names()));
  sub->add_option("--frames", opts->frames, "frames per seed")->check(CLI::Range(1, 100000));
  sub->add_option("--variant", opts->variants, "NAME:key=value,key=value (applied after -c/--set)");
  sub->add_option("-o,--output", opts->out, "JSON file with the totals per variant and per seed");
  sub->add_flag("-q,--quiet", opts->quiet, "no progress line");
  opts->config.add_to(*sub);
  return [opts]() { return run(*opts); };
});

}  // namespace
}  // namespace tidewatch::cli
