// `tidewatch sim vehicle --listen udp:127.0.0.1:PORT [--frames tcp:127.0.0.1:PORT] [--course SEED | --pool]
//                        [-o DIR] [--duration-s T] [--wait-s W] [-c FILE] [--set key=value]...`
//
// A simulated ROV, run as its own process like an ArduSub SITL (docs/vehicle_sim.md):
//   - MAVLink 2 pilot input (MANUAL_CONTROL / RC_CHANNELS_OVERRIDE) arrives on the UDP --listen address;
//     the vehicle answers with its own HEARTBEAT (MAV_TYPE_SUBMARINE) at 1 Hz to the last sender;
//   - the camera view at the vehicle's pose is rendered by the synthetic underwater renderer once per
//     frame period and served over TCP (--frames, docs/mavlink.md "frames") to one connected controller;
//   - lock-step: after serving frame k the simulator waits up to --wait-s (real time) for pilot input,
//     then advances the vehicle by one frame period (1 / frame_rate_hz of simulated time) whether or not
//     input came; the vehicle's own failsafe (failsafe_timeout_s of simulated time) stops the thrusters,
//     and while it is active (the controller went quiet) the simulator no longer waits;
//   - collisions (a sphere of vehicle_radius_m against the world, seabed included) are checked at every
//     integration step; the run ends at a collision, at the goal, at --duration-s or when the
//     controller disconnects.
// Output in DIR: trajectory.csv (one row per frame), summary.json, world.json.
#include <Eigen/Dense>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli.hpp"
#include "output_files.hpp"
#include "tidewatch/link/frame_transport.hpp"
#include "tidewatch/link/mavlink.hpp"
#include "tidewatch/link/udp.hpp"
#include "tidewatch/sim/vehicle_scene.hpp"
#include "tidewatch/sim/rov_dynamics.hpp"
#include "tidewatch/sim/underwater_renderer.hpp"
#include "tidewatch/sim/underwater_world.hpp"

namespace tidewatch::cli {
namespace {

/// Everything `tidewatch sim vehicle` reads from -c / --set (`tidewatch config --dump sim_vehicle`): the
/// vehicle and scene keys `sim courses` has too.
struct SimVehicleConfig : sim::SimulatedVehicleScene {
  void describe(ParamList& list) { SimulatedVehicleScene::describe(list, "reaching the goal within this ends the run"); }
};

const bool kConfigRegistered =
    register_config_of<SimVehicleConfig>("sim_vehicle", "the simulated vehicle (`tidewatch sim vehicle`)");

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

const bool kRegistered = register_command(
    [](CLI::App& parent) {
      auto* sub = parent.add_subcommand("vehicle", "simulated ROV: MAVLink in over UDP, camera frames out over TCP");
      struct Opts {
        std::string listen;
        std::string frames;
        int course_seed = 1;
        bool pool = false;
        std::string out;
        bool overwrite = false;
        double duration_s = 120.0;
        double wait_s = 0.5;
        double connect_timeout_s = 30.0;
        ConfigOptions config;
      };
      auto opts = std::make_shared<Opts>();
      sub->add_option("--listen", opts->listen, "MAVLink endpoint to listen on, udp:HOST:PORT")->required();
      sub->add_option("--frames", opts->frames, "frame server endpoint, tcp:HOST:PORT (default: --listen port + 1)");
      sub->add_option("--course", opts->course_seed, "seed of the obstacle course (default 1)")
          ->check(CLI::Range(0, 2147483647));
      sub->add_flag("--pool", opts->pool, "the paper's pool scene instead of a course");
      sub->add_option("-o,--output", opts->out, "output directory (trajectory.csv, summary.json, world.json)");
      sub->add_flag("--overwrite", opts->overwrite, "write into a non-empty output directory");
      sub->add_option("--duration-s", opts->duration_s, "simulated time limit")->check(CLI::Range(0.1, 1e6));
      sub->add_option("--wait-s", opts->wait_s, "real time to wait for pilot input after each frame")
          ->check(CLI::Range(0.0, 60.0));
      sub->add_option("--connect-timeout-s", opts->connect_timeout_s, "real time to wait for the controller")
          ->check(CLI::Range(0.0, 3600.0));
      opts->config.add_to(*sub);
      return [opts]() -> int {
        SimVehicleConfig config = load_config<SimVehicleConfig>(opts->config);
        try {
          config.validate();
        } catch (const ConfigError& e) {
          throw UserError(kExitConfig, e.what());
        }
        namespace fs = std::filesystem;
        if (!opts->out.empty()) prepare_output_dir(opts->out, opts->overwrite);

        // The world and the vehicle at its start, facing the goal.
        const sim::UnderwaterWorld world = opts->pool ? sim::UnderwaterWorld::pool(config.pool)
                                                      : sim::UnderwaterWorld::course(static_cast<std::uint64_t>(opts->course_seed), config.course);
        const sim::UnderwaterRenderer renderer(config.render);
        sim::RovState start;
        start.x_m = world.start_m.x();
        start.y_m = world.start_m.y();
        start.z_m = world.start_m.z();
        start.yaw_rad = std::atan2(world.goal_m.y() - world.start_m.y(), world.goal_m.x() - world.start_m.x());
        config.vehicle.dynamics.surface_z_m = world.surface_z_m();
        sim::SimulatedRov rov(config.vehicle, start);

        // The two endpoints.
        link::UdpEndpoint mav_at, frames_at;
        try {
          mav_at = link::UdpEndpoint::parse(opts->listen, true);
          if (opts->frames.empty()) {
            if (mav_at.port == 65535) {
              throw UserError(kExitUsage, "--listen " + opts->listen + ": no port + 1 for the frames; give --frames");
            }
            frames_at = mav_at;
            frames_at.scheme = "tcp";
            frames_at.port = static_cast<std::uint16_t>(mav_at.port == 0 ? 0 : mav_at.port + 1);
          } else {
            frames_at = link::parse_endpoint(opts->frames, "tcp", true);
          }
        } catch (const link::LinkError& e) {
          throw UserError(kExitUsage, e.what());
        }
        std::unique_ptr<link::UdpSocket> mav;
        std::unique_ptr<link::FrameServer> frames;
        try {
          mav = std::make_unique<link::UdpSocket>(link::resolve(mav_at));
          frames = std::make_unique<link::FrameServer>(frames_at);
        } catch (const link::LinkError& e) {
          throw UserError(kExitInput, e.what());
        }
        std::cerr << "sim vehicle: MAVLink on udp:" << mav->local_address().to_string() << ", frames on tcp:"
                  << frames->local_address().to_string() << " (" << config.render.width_px << "x"
                  << config.render.height_px << " at " << config.frame_rate_hz << " Hz), "
                  << (opts->pool ? std::string("pool") : "course " + std::to_string(opts->course_seed)) << std::endl;
        if (!frames->wait_for_client(opts->connect_timeout_s)) {
          throw UserError(kExitInput, "no controller connected to tcp:" + frames->local_address().to_string() +
                                          " within " + std::to_string(opts->connect_timeout_s) + " s");
        }

        std::ofstream csv;
        if (!opts->out.empty()) {
          csv.open(fs::path(opts->out) / "trajectory.csv");
          if (!csv) throw UserError(kExitOutput, opts->out + "/trajectory.csv: cannot write");
          csv << "frame,time_s,x_m,y_m,z_m,yaw_rad,surge_mps,sway_mps,heave_mps,yaw_rate_radps,clearance_m,"
                 "failsafe,u_s,u_y,u_h,pilot_inputs\n";
          csv << std::setprecision(9);
        }

        link::FrameParser parser;
        link::FrameEncoder vehicle_encoder(static_cast<std::uint8_t>(config.vehicle.system_id), link::kMavCompIdAutopilot1);
        std::optional<link::SocketAddress> gcs;
        double last_heartbeat_s = -1e9;
        const double frame_period_s = 1.0 / config.frame_rate_hz;
        const double h = config.vehicle.dynamics.step_s;
        auto centre = [&]() {
          const auto& s = rov.state();
          return Eigen::Vector3d(s.x_m, s.y_m, s.z_m);
        };
        double min_clearance = world.clearance_m(centre()) - config.vehicle_radius_m;
        double distance_m = 0.0;
        std::string outcome = "timeout";
        std::optional<Eigen::Vector3d> collision_at;
        double collision_time_s = 0.0;
        std::uint64_t frames_without_input = 0;
        const auto wall_start = std::chrono::steady_clock::now();
        std::uint32_t k = 0;
        for (;; ++k) {
          const double t = rov.time_s();
          // 1. The camera view at the vehicle's pose, served to the controller.
          const auto& s = rov.state();
          sim::CameraPose pose;
          pose.position_m = centre() + config.camera_forward_m * Eigen::Vector3d(std::cos(s.yaw_rad), std::sin(s.yaw_rad), 0.0);
          pose.yaw_rad = s.yaw_rad;
          const sim::UnderwaterFrame view = renderer.render(world, pose, static_cast<int>(k), t);
          if (!frames->send(link::FrameMessage{k, t, view.bgr}, 10.0)) {
            outcome = "controller_disconnected";
            break;
          }
          // 2. Pilot input for this frame (lock-step, bounded real-time wait).
          // Waits only while the controller is flying the vehicle (or has not started yet); once its
          // input stopped long enough to trip the failsafe, the simulation runs on without waiting.
          const bool lock_step = rov.pilot_inputs() == 0 || !rov.failsafe_active();
          bool got = false;
          const auto wait_start = std::chrono::steady_clock::now();
          for (;;) {
            const double left = got || !lock_step ? 0.0 : opts->wait_s - seconds_since(wait_start);
            auto d = mav->receive(std::max(0.0, left));
            if (!d) break;
            gcs = d->from;
            for (const link::Frame& f : parser.push(d->bytes)) got = rov.on_frame(f) || got;
          }
          if (!got) ++frames_without_input;
          // 3. The vehicle's HEARTBEAT, 1 Hz of simulated time, to whoever commands it.
          if (gcs && t - last_heartbeat_s >= 1.0) {
            link::Heartbeat hb;
            hb.type = link::kMavTypeSubmarine;
            hb.autopilot = link::kMavAutopilotArdupilotmega;
            hb.base_mode = 128 | 1;  // armed, custom mode
            hb.custom_mode = 19;     // ArduSub MANUAL
            hb.system_status = rov.failsafe_active() ? 5 /*CRITICAL*/ : link::kMavStateActive;
            mav->send_to(vehicle_encoder.encode(hb), *gcs);
            last_heartbeat_s = t;
          }
          // 4. One frame period of dynamics, checking for collisions at every step.
          const double t_next = t + frame_period_s;
          while (rov.time_s() + 0.5 * h <= t_next) {
            const Eigen::Vector3d before = centre();
            rov.step();
            distance_m += (centre() - before).norm();
            const double c = world.clearance_m(centre()) - config.vehicle_radius_m;
            min_clearance = std::min(min_clearance, c);
            if (world.collides(centre(), config.vehicle_radius_m)) {
              collision_at = centre();
              collision_time_s = rov.time_s();
              break;
            }
          }
          const auto& now = rov.state();
          if (csv.is_open()) {
            csv << k << ',' << rov.time_s() << ',' << now.x_m << ',' << now.y_m << ',' << now.z_m << ',' << now.yaw_rad
                << ',' << now.surge_mps << ',' << now.sway_mps << ',' << now.heave_mps << ',' << now.yaw_rate_radps
                << ',' << world.clearance_m(centre()) - config.vehicle_radius_m << ',' << (rov.failsafe_active() ? 1 : 0)
                << ',' << rov.setpoints().surge << ',' << rov.setpoints().yaw << ',' << rov.setpoints().heave << ','
                << rov.pilot_inputs() << '\n';
          }
          if (collision_at) {
            outcome = "collision";
            break;
          }
          if ((centre() - world.goal_m).norm() <= config.goal_radius_m) {
            outcome = "goal";
            break;
          }
          if (rov.time_s() >= opts->duration_s) break;
        }
        const double wall_s = seconds_since(wall_start);

        nlohmann::json summary{
            {"outcome", outcome},
            {"scene", opts->pool ? nlohmann::json("pool") : nlohmann::json({{"course_seed", opts->course_seed}})},
            {"frames", frames->stats().frames_sent},
            {"time_s", rov.time_s()},
            {"wall_time_s", wall_s},
            {"distance_m", distance_m},
            {"min_clearance_m", min_clearance},
            {"final_position_m", {rov.state().x_m, rov.state().y_m, rov.state().z_m}},
            {"goal_m", {world.goal_m.x(), world.goal_m.y(), world.goal_m.z()}},
            {"distance_to_goal_m", (centre() - world.goal_m).norm()},
            {"pilot_inputs", rov.pilot_inputs()},
            {"frames_without_input", frames_without_input},
            {"failsafe_trips", rov.failsafe_trips()},
            {"mavlink", {{"frames_ok", parser.stats().frames_ok},
                         {"crc_errors", parser.stats().crc_errors},
                         {"dropped", parser.stats().frames_dropped()},
                         {"sequence_gaps", parser.stats().sequence_gaps}}},
            {"frame_server", {{"sent", frames->stats().frames_sent}, {"dropped", frames->stats().frames_dropped}}}};
        if (collision_at) {
          double d = 0.0;
          const int nearest = world.nearest(*collision_at, &d);
          summary["collision"] = {{"time_s", collision_time_s},
                                  {"position_m", {collision_at->x(), collision_at->y(), collision_at->z()}},
                                  {"with", nearest < 0 ? std::string("seabed")
                                                       : world.primitives()[static_cast<std::size_t>(nearest)].label}};
        }
        if (!opts->out.empty()) {
          csv.close();
          if (!csv) throw UserError(kExitOutput, opts->out + "/trajectory.csv: write failed");
          std::ofstream js(fs::path(opts->out) / "summary.json");
          js << summary.dump(2) << "\n";
          std::ofstream wj(fs::path(opts->out) / "world.json");
          wj << sim::to_json(world).dump(1) << "\n";
          if (!js || !wj) throw UserError(kExitOutput, opts->out + ": cannot write summary.json / world.json");
        }
        std::cerr << "sim vehicle: " << outcome << " after " << rov.time_s() << " s simulated (" << frames->stats().frames_sent
                  << " frames, " << wall_s << " s wall), distance " << distance_m << " m, min clearance "
                  << min_clearance << " m, " << rov.pilot_inputs() << " pilot inputs, " << rov.failsafe_trips()
                  << " failsafe trips" << std::endl;
        return kExitOk;
      };
    },
    "sim");

}  // namespace
}  // namespace tidewatch::cli
