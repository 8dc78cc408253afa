// `tidewatch sim courses --n 100 --seed S [-o OUT] [--methods udcp,superpixel,straight] [--threads 2]
//                        [--no-pool] [--plot K] [-c FILE] [--set key=value]... [--overwrite]`
//
// The course benchmark (docs/courses.md): N seeded obstacle courses (UnderwaterWorld::course,
// seeds S .. S+N-1) and the paper's pool, each flown in-process by every method with the same vehicle,
// mixing, renderer and lock-step as `tidewatch sim vehicle` (courses::fly). Prints the markdown table of the
// courses and of the pool on stdout; with -o writes OUT/courses.md, OUT/courses.jsonl (one line per
// scene and method), OUT/trajectories.png (top view of the first K courses and the pool, one colour per
// method), OUT/pool_depth.png and OUT/pool_depth.csv (vehicle height over time in the pool).
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "cli.hpp"
#include "output_files.hpp"
#include "tidewatch/baseline/training.hpp"
#include "tidewatch/courses/course_controllers.hpp"
#include "tidewatch/courses/course_runner.hpp"

namespace tidewatch::cli {
namespace {

/// Everything `tidewatch sim courses` reads from -c / --set (`tidewatch config --dump sim_courses`).
struct CoursesConfig {
  courses::ClosedLoopConfig loop;
  underwater::UnderwaterConfig udcp;           ///< the paper's method (published defaults but the resolution)
  underwater::UnderwaterConfig udcp_improved;  ///< the same with the options docs/courses.md proposes
  baseline::SuperpixelConfig superpixel;       ///< the baseline
  double straight_surge = 1.0;                 ///< going straight: this surge setpoint, no yaw, no heave
  int training_seed = 1000000;                 ///< superpixel training courses: seeds from this one
  int training_frames = 24;                    ///< superpixel training views (4 per course)

  CoursesConfig() {
    // Benchmark resolution: 320x180 (half the paper's 640x360). Every *_px size of both methods is given
    // at 640 px and scaled with the working width (patch 15 -> 7, r 20 -> 10).
    loop.render.width_px = 320;
    loop.render.height_px = 180;
    udcp.frame.width_px = 320;
    udcp.frame.height_px = 180;
    udcp_improved = udcp;
    // The safety radius 1.75 x (docs/courses.md "Improvement"): the escape circle keeps the vehicle's
    // 0.25 m body clear of gap edges and pillars that leave the 80 degree field of view beside it.
    udcp_improved.roi.radius_px = 35.0;
    superpixel.frame.width_px = 320;
    superpixel.frame.height_px = 180;
    superpixel.slic.scale = 0.5;       // SLIC on 160x90 ([12]: a low-resolution image)
    superpixel.slic.region_size_px = 5;  // ~576 superpixels, as 20 px at 640x360
    // Shorter courses than `sim vehicle`'s 40 m (the same obstacle densities, 2 walls, 1 dead end) and a
    // time limit of 2.5 times the straight-line time at top speed: 100 courses in minutes.
    loop.course.length_m = 30.0;
    loop.duration_s = 110.0;
  }

  void describe(ParamList& list) {
    loop.describe(list);
    {
      ScopedPrefix s(list, "udcp");
      udcp.describe(list);
    }
    {
      ScopedPrefix s(list, "udcp_improved");
      udcp_improved.describe(list);
    }
    {
      ScopedPrefix s(list, "superpixel");
      superpixel.describe(list);
    }
    list.add("straight.surge", &straight_surge, -1.0, 1.0, "1", "surge setpoint of the going-straight method");
    list.add("superpixel_training.seed", &training_seed, 0, 2147483647, "1",
             "first course seed of the superpixel training views (keep apart from --seed .. --seed + n)");
    list.add("superpixel_training.frames", &training_frames, 1, 1000, "1", "superpixel training views");
  }
  void validate() const {
    loop.validate();
    udcp.validate();
    udcp_improved.validate();
    superpixel.validate();
  }
};

const bool kConfigRegistered =
    register_config_of<CoursesConfig>("sim_courses", "the course benchmark (`tidewatch sim courses`): the flights, the methods flown and their configs");

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json to_json(const courses::MethodSummary& s) {
  return {{"method", s.method},
          {"flights", s.flights},
          {"goal", s.goal},
          {"timeout", s.timeout},
          {"collision", s.collision},
          {"collision_free_share", s.collision_free_share},
          {"mean_distance_to_collision_m", number_or_null(s.mean_distance_to_collision_m)},
          {"distance_per_collision_m", number_or_null(s.distance_per_collision_m)},
          {"mean_distance_m", s.mean_distance_m},
          {"mean_min_clearance_m", number_or_null(s.mean_min_clearance_m)},
          {"worst_min_clearance_m", number_or_null(s.worst_min_clearance_m)},
          {"mean_processing_ms", number_or_null(s.mean_processing_ms)},
          {"control_rate_hz", number_or_null(s.control_rate_hz)},
          {"fallback_share", s.fallback_share},
          {"frames", s.frames}};
}

/// Height of the vehicle over time, one curve per method.
cv::Mat draw_depth_plot(const std::vector<const courses::FlightResult*>& flights, const std::vector<std::string>& names,
                        const std::vector<cv::Scalar>& colours, double surface_z, double floor_z, double duration_s,
                        const std::string& title) {
  const int w = 760, h = 260, left = 50, right = 230, top = 24, bottom = 30;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double z_lo = floor_z - 0.05, z_hi = surface_z + 0.05;
  auto to_px = [&](double t, double z) {
    return cv::Point(left + static_cast<int>(std::lround((w - left - right) * t / duration_s)),
                     top + static_cast<int>(std::lround((h - top - bottom) * (z_hi - z) / (z_hi - z_lo))));
  };
  cv::line(img, to_px(0, surface_z), to_px(duration_s, surface_z), cv::Scalar(200, 120, 0), 1);
  cv::line(img, to_px(0, floor_z), to_px(duration_s, floor_z), cv::Scalar(80, 80, 80), 1);
  cv::putText(img, "surface", to_px(0, surface_z) + cv::Point(4, -3), cv::FONT_HERSHEY_SIMPLEX, 0.35,
              cv::Scalar(200, 120, 0), 1, cv::LINE_AA);
  cv::putText(img, "floor", to_px(0, floor_z) + cv::Point(4, -3), cv::FONT_HERSHEY_SIMPLEX, 0.35,
              cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  for (std::size_t i = 0; i < flights.size(); ++i) {
    cv::Point prev;
    bool first = true;
    for (const auto& s : flights[i]->trajectory) {
      const cv::Point p = to_px(std::min(s.time_s, duration_s), s.position_m.z());
      if (!first) cv::line(img, prev, p, colours[i % colours.size()], 2, cv::LINE_AA);
      prev = p;
      first = false;
    }
    cv::putText(img, names[i] + " (" + courses::to_string(flights[i]->outcome) + ")",
                {w - right + 6, top + 16 + 18 * static_cast<int>(i)}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                colours[i % colours.size()], 1, cv::LINE_AA);
  }
  cv::rectangle(img, to_px(0, z_hi), to_px(duration_s, z_lo), cv::Scalar(0, 0, 0), 1);
  std::ostringstream axis;
  axis << "time 0 .. " << duration_s << " s; height " << z_lo << " .. " << z_hi << " m";
  cv::putText(img, axis.str(), {left, h - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, title, {left, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return img;
}

void write_image(const std::string& path, const cv::Mat& img) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    throw UserError(kExitOutput, path + ": cannot write: " + e.what());
  }
  if (!ok) throw UserError(kExitOutput, path + ": cannot write");
}

const bool kRegistered = register_command(
    [](CLI::App& parent) {
      auto* sub = parent.add_subcommand("courses", "course benchmark: N seeded obstacle courses and the pool, "
                                                   "flown in-process by each method");
      struct Opts {
        int n = 100;
        long seed = 1;
        std::string out;
        bool overwrite = false;
        std::string methods = "udcp,superpixel,straight";
        int threads = 2;
        bool no_pool = false;
        int plot = 4;
        bool quiet = false;
        ConfigOptions config;
      };
      auto opts = std::make_shared<Opts>();
      sub->add_option("--n", opts->n, "number of courses")->check(CLI::Range(0, 100000));
      sub->add_option("--seed", opts->seed, "seed of the first course (courses use seed .. seed + n - 1)")
          ->check(CLI::Range(0L, 2147483647L));
      sub->add_option("-o,--output", opts->out, "output directory (courses.md, courses.jsonl, plots)");
      sub->add_flag("--overwrite", opts->overwrite, "write into a non-empty output directory");
      sub->add_option("--methods", opts->methods, "comma-separated: udcp, udcp-improved, superpixel, straight");
      sub->add_option("--threads", opts->threads, "worker threads (results do not depend on it)")
          ->check(CLI::Range(1, 64));
      sub->add_flag("--no-pool", opts->no_pool, "leave out the pool scene");
      sub->add_option("--plot", opts->plot, "courses drawn in trajectories.png")->check(CLI::Range(0, 100));
      sub->add_flag("-q,--quiet", opts->quiet, "no progress line");
      opts->config.add_to(*sub);
      return [opts]() -> int {
        CoursesConfig config = load_config<CoursesConfig>(opts->config);
        try {
          config.validate();
        } catch (const ConfigError& e) {
          throw UserError(kExitConfig, e.what());
        }
        const std::vector<std::string> method_names = split_list(opts->methods);
        if (method_names.empty()) throw UserError(kExitUsage, "--methods: empty list");
        for (const auto& m : method_names) {
          if (m != "udcp" && m != "udcp-improved" && m != "superpixel" && m != "straight") {
            throw UserError(kExitUsage,
                            "--methods: unknown method '" + m + "' (udcp, udcp-improved, superpixel, straight)");
          }
        }
        namespace fs = std::filesystem;
        if (!opts->out.empty()) prepare_output_dir(opts->out, opts->overwrite);
        const auto wall_start = std::chrono::steady_clock::now();

        // The scenes.
        std::vector<courses::CourseScene> scenes;
        try {
          scenes = courses::make_courses(opts->seed, opts->n, config.loop.course);
        } catch (const std::exception& e) {
          throw UserError(kExitConfig, std::string("course: ") + e.what());
        }
        const int n_courses = static_cast<int>(scenes.size());
        if (!opts->no_pool) {
          scenes.push_back(courses::make_pool_scene(config.loop));
        }

        // The methods. The superpixel model is trained here on rendered course views with ground truth.
        std::vector<courses::ControllerFactory> methods;
        std::string training_note;
        for (const auto& m : method_names) {
          if (m == "udcp") {
            const underwater::UnderwaterConfig c = config.udcp;
            methods.push_back({"udcp", [c]() { return courses::make_udcp_controller(c); }});
          } else if (m == "udcp-improved") {
            const underwater::UnderwaterConfig c = config.udcp_improved;
            methods.push_back({"udcp-improved", [c]() { return courses::make_udcp_controller(c); }});
          } else if (m == "superpixel") {
            const sim::UnderwaterRenderer renderer(config.loop.render);
            const auto samples = courses::course_training_samples(config.training_seed, config.training_frames,
                                                              config.loop.course, renderer);
            const baseline::TrainingResult trained = baseline::train_water_model(samples, config.superpixel);
            std::ostringstream note;
            note << "superpixel model: trained on " << samples.size() << " rendered views of courses "
                 << config.training_seed << ".." << config.training_seed + (config.training_frames - 1) / 4
                 << " (ground-truth free masks), " << trained.model.prototypes.size() << " prototypes, threshold "
                 << trained.model.ssd_threshold << ", balanced accuracy on its training superpixels "
                 << trained.threshold.balanced_accuracy;
            training_note = note.str();
            const baseline::WaterModel model = trained.model;
            const baseline::SuperpixelConfig sc = config.superpixel;
            const underwater::UnderwaterConfig uc = config.udcp;
            methods.push_back({"superpixel", [sc, model, uc]() { return courses::make_superpixel_controller(sc, model, uc); }});
          } else {
            const double surge = config.straight_surge;
            methods.push_back({"straight", [surge]() { return courses::make_straight_controller(surge); }});
          }
        }
        if (!training_note.empty() && !opts->quiet) std::cerr << "sim courses: " << training_note << std::endl;

        // Both cores go to the courses; OpenCV's own threads inside the renderer would only compete.
        const int saved_cv_threads = cv::getNumThreads();
        if (opts->threads > 1) cv::setNumThreads(1);
        auto last = std::chrono::steady_clock::now() - std::chrono::seconds(10);
        const bool tty = isatty(fileno(stderr)) != 0;
        auto progress = [&](int done, int total) {
          const auto now = std::chrono::steady_clock::now();
          if (opts->quiet || (done < total && now - last < std::chrono::milliseconds(tty ? 250 : 5000))) return;
          last = now;
          const double s = std::chrono::duration<double>(now - wall_start).count();
          std::fprintf(stderr, "%ssim courses: %d/%d flights, %.0f s%s", tty ? "\r" : "", done, total, s,
                       tty ? "   " : "\n");
          if (tty && done == total) std::fprintf(stderr, "\n");
        };
        std::vector<courses::CourseRun> runs;
        try {
          runs = courses::run_benchmark(scenes, methods, config.loop, opts->threads, progress);
        } catch (const ConfigError& e) {
          cv::setNumThreads(saved_cv_threads);
          throw UserError(kExitConfig, e.what());
        }
        cv::setNumThreads(saved_cv_threads);
        const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

        const auto course_summary = courses::summarise(runs, methods, [&](int s) { return s < n_courses; });
        std::ostringstream md;
        if (n_courses > 0) md << "## Courses: " << n_courses << " (seeds " << opts->seed << ".." << opts->seed + n_courses - 1 << "), "
           << config.loop.render.width_px << "x" << config.loop.render.height_px << " at " << config.loop.frame_rate_hz
           << " Hz, time limit " << config.loop.duration_s << " s\n\n"
           << courses::markdown_table(course_summary) << "\n";
        if (!opts->no_pool) {
          const auto pool_summary = courses::summarise(runs, methods, [&](int s) { return s == n_courses; });
          md << "## Pool (radius " << config.loop.pool.radius_m << " m, depth " << config.loop.pool.depth_m
             << " m, white floor, " << config.loop.pool.cones << " cones)\n\n"
             << "| method | outcome | time (s) | distance (m) | min clearance (m) | height min / mean / max (m) | time at "
                "the surface | fallback frames | collided with |\n|---|---|---|---|---|---|---|---|---|\n";
          for (const auto& r : runs) {
            if (r.scene != n_courses) continue;
            const auto& f = r.flight;
            const double surface_z = scenes[static_cast<std::size_t>(n_courses)].world.surface_z_m();
            double z_sum = 0.0;
            int at_surface = 0;
            for (const auto& smp : f.trajectory) {
              z_sum += smp.position_m.z();
              at_surface += smp.position_m.z() >= surface_z - 0.02;  // within 2 cm of the surface
            }
            const double n_samples = std::max<double>(1.0, static_cast<double>(f.trajectory.size()));
            char line[512];
            std::snprintf(line, sizeof(line), "| %s | %s | %.1f | %.2f | %.3f | %.3f / %.3f / %.3f | %.1f %% | %.1f %% | %s |\n",
                          methods[static_cast<std::size_t>(r.method)].name.c_str(), courses::to_string(f.outcome), f.time_s,
                          f.distance_m, f.min_clearance_m, f.min_z_m, z_sum / n_samples, f.max_z_m,
                          100.0 * at_surface / n_samples,
                          f.frames > 0 ? 100.0 * f.fallback_frames / f.frames : 0.0,
                          f.collision_with.empty() ? "-" : f.collision_with.c_str());
            md << line;
          }
          md << "\n";
        }
        if (!training_note.empty()) md << training_note << "\n\n";
        for (const auto& m : method_names) {
          if (m != "udcp-improved") continue;
          // The keys where udcp-improved differs from udcp.
          underwater::UnderwaterConfig a = config.udcp, b = config.udcp_improved;
          std::istringstream da(describe(a).dump_yaml()), db(describe(b).dump_yaml());
          std::string la, lb, section, diff;
          while (std::getline(da, la) && std::getline(db, lb)) {
            if (!la.empty() && la[0] != ' ' && la[0] != '#') section = la.substr(0, la.find(':'));
            if (la != lb) {
              std::string key = lb.substr(0, lb.find('#'));
              key = key.substr(key.find_first_not_of(' '));
              key = key.substr(0, key.find_last_not_of(' ') + 1);
              diff += (diff.empty() ? "" : ", ") + section + "." + key;
            }
          }
          md << "udcp-improved = udcp with " << (diff.empty() ? std::string("no change") : diff) << "\n\n";
        }
        char wall[128];
        std::snprintf(wall, sizeof(wall), "Wall time %.0f s on %d worker thread(s).\n", wall_s, opts->threads);
        md << wall;
        std::cout << md.str() << std::flush;

        if (!opts->out.empty()) {
          const fs::path out(opts->out);
          std::ofstream mdf(out / "courses.md");
          mdf << md.str();
          std::ofstream jl(out / "courses.jsonl");
          for (const auto& r : runs) {
            const auto& sc = scenes[static_cast<std::size_t>(r.scene)];
            const auto& f = r.flight;
            nlohmann::json j{{"scene", sc.name},
                             {"seed", sc.seed < 0 ? nlohmann::json(nullptr) : nlohmann::json(sc.seed)},
                             {"method", methods[static_cast<std::size_t>(r.method)].name},
                             {"outcome", courses::to_string(f.outcome)},
                             {"stalled", f.stalled},
                             {"time_s", f.time_s},
                             {"frames", f.frames},
                             {"distance_m", f.distance_m},
                             {"min_clearance_m", f.min_clearance_m},
                             {"distance_to_goal_m", f.distance_to_goal_m},
                             {"final_position_m", {f.final_position_m.x(), f.final_position_m.y(), f.final_position_m.z()}},
                             {"min_z_m", f.min_z_m},
                             {"max_z_m", f.max_z_m},
                             {"fallback_frames", f.fallback_frames},
                             {"neutral_frames", f.neutral_frames},
                             {"mean_processing_ms", f.frames > 0 ? f.processing_ms_total / f.frames : 0.0}};
            if (!f.collision_with.empty()) j["collision_with"] = f.collision_with;
            jl << j.dump() << "\n";
          }
          nlohmann::json summary{{"courses", n_courses}, {"seed", opts->seed}, {"wall_time_s", wall_s},
                                 {"threads", opts->threads}, {"methods", nlohmann::json::array()}};
          for (const auto& s : course_summary) summary["methods"].push_back(to_json(s));
          std::ofstream sj(out / "summary.json");
          sj << summary.dump(2) << "\n";
          if (!mdf || !jl || !sj) throw UserError(kExitOutput, opts->out + ": cannot write courses.md / courses.jsonl");

          // Trajectories: the first --plot courses and the pool, stacked, one colour per method.
          const std::vector<cv::Scalar> colours{cv::Scalar(0, 0, 220), cv::Scalar(200, 60, 0), cv::Scalar(0, 150, 0),
                                                cv::Scalar(160, 0, 160)};
          std::vector<cv::Mat> panels;
          auto flights_of = [&](int scene) {
            std::vector<const courses::FlightResult*> f(methods.size(), nullptr);
            for (const auto& r : runs) {
              if (r.scene == scene) f[static_cast<std::size_t>(r.method)] = &r.flight;
            }
            return f;
          };
          std::string legend;
          const char* colour_names[] = {"red", "blue", "green", "purple"};
          for (std::size_t m = 0; m < methods.size(); ++m) {
            legend += (m ? ", " : "") + methods[m].name + " " + colour_names[m % 4];
          }
          for (int c = 0; c < std::min(opts->plot, n_courses); ++c) {
            const auto& sc = scenes[static_cast<std::size_t>(c)];
            panels.push_back(courses::draw_top_view(sc.world, config.loop.course.cruise_z_m, flights_of(c), colours, 20.0,
                                                "seed " + std::to_string(sc.seed) + ": " + legend +
                                                    " (x collision, square timeout)",
                                                config.loop.goal_radius_m));
          }
          if (!opts->no_pool) {
            const auto& pw = scenes[static_cast<std::size_t>(n_courses)].world;
            cv::Mat pool = courses::draw_top_view(pw, pw.start_m.z(), flights_of(n_courses), colours, 120.0, "pool: " + legend,
                                              config.loop.pool_goal_radius_m);
            const auto fl = flights_of(n_courses);
            cv::Mat depth = draw_depth_plot(fl, method_names, colours, pw.surface_z_m(), pw.seabed().z_m,
                                            config.loop.pool_duration_s, "pool: vehicle height over time");
            write_image((out / "pool_depth.png").string(), depth);
            std::ofstream csv(out / "pool_depth.csv");
            csv << "method,time_s,z_m,x_m,y_m,heave_setpoint,source\n";
            for (std::size_t m = 0; m < fl.size(); ++m) {
              for (const auto& s : fl[m]->trajectory) {
                csv << methods[m].name << ',' << s.time_s << ',' << s.position_m.z() << ',' << s.position_m.x() << ','
                    << s.position_m.y() << ',' << s.setpoints.heave << ',' << to_string(s.source) << '\n';
              }
            }
            panels.push_back(pool);
          }
          if (!panels.empty()) {
            int width = 0;
            for (const auto& p : panels) width = std::max(width, p.cols);
            std::vector<cv::Mat> padded;
            for (const auto& p : panels) {
              cv::Mat q(p.rows + 6, width, CV_8UC3, cv::Scalar(255, 255, 255));
              p.copyTo(q(cv::Rect(0, 0, p.cols, p.rows)));
              padded.push_back(q);
            }
            cv::Mat all;
            cv::vconcat(padded, all);
            write_image((out / "trajectories.png").string(), all);
          }
        }
        return kExitOk;
      };
    },
    "sim");

}  // namespace
}  // namespace tidewatch::cli
