// `tidewatch sim vehicle --listen udp:127.0.0.1:PORT [--frames tcp:127.0.0.1:PORT] [--course SEED | --pool]
//                        [-o DIR] [--duration-s T] [--wait-s W] [-c FILE] [--set key=value]...`
//
// A simulated ROV, run as its own process like an ArduSub SITL (docs/vehicle_sim.md). The frame loop is
// sim::VehicleSimulator (MAVLink in over UDP with one parser per sender, camera frames out over TCP,
// lock-step with a bounded wait, the vehicle's failsafe); this command opens the endpoints, runs it and
// writes trajectory.csv (one row per frame), summary.json and world.json in DIR.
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
#include "tidewatch/link/udp.hpp"
#include "tidewatch/link/vehicle_port.hpp"
#include "tidewatch/sim/vehicle_simulator.hpp"
#include "tidewatch/sim/underwater_world.hpp"

namespace tidewatch::cli {
namespace {

const bool kConfigRegistered =
    register_config_of<sim::VehicleSimulatorConfig>("sim_vehicle", "the simulated vehicle (`tidewatch sim vehicle`)");

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void write_csv_header(std::ostream& csv, std::size_t thrusters) {
  csv << "frame,time_s,x_m,y_m,z_m,yaw_rad,surge_mps,sway_mps,heave_mps,yaw_rate_radps,clearance_m,"
         "failsafe,u_s,u_y,u_h,pilot_inputs,served,input";
  for (std::size_t i = 0; i < thrusters; ++i) csv << ",thrust_" << i + 1;
  csv << '\n';
}

void write_csv_row(std::ostream& csv, const sim::VehicleFrameRecord& r) {
  const auto& s = r.state;
  csv << r.frame << ',' << r.time_s << ',' << s.x_m << ',' << s.y_m << ',' << s.z_m << ',' << s.yaw_rad << ','
      << s.surge_mps << ',' << s.sway_mps << ',' << s.heave_mps << ',' << s.yaw_rate_radps << ',' << r.clearance_m << ','
      << (r.failsafe ? 1 : 0) << ',' << r.setpoints.surge << ',' << r.setpoints.yaw << ',' << r.setpoints.heave << ','
      << r.pilot_inputs << ',' << (r.served ? 1 : 0) << ',' << (r.input ? 1 : 0);
  for (double t : r.thrust) csv << ',' << t;
  csv << '\n';
}

nlohmann::json optional_time(const std::optional<double>& t) { return t ? nlohmann::json(*t) : nlohmann::json(nullptr); }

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
      sub->add_option("--wait-s", opts->wait_s, "real time to wait per frame for the controller to take it and answer")
          ->check(CLI::Range(0.0, 60.0));
      sub->add_option("--connect-timeout-s", opts->connect_timeout_s, "real time to wait for the controller")
          ->check(CLI::Range(0.0, 3600.0));
      opts->config.add_to(*sub);
      return [opts]() -> int {
        auto config = load_config<sim::VehicleSimulatorConfig>(opts->config);
        try {
          config.validate();
        } catch (const ConfigError& e) {
          throw UserError(kExitConfig, e.what());
        }
        namespace fs = std::filesystem;
        if (!opts->out.empty()) prepare_output_dir(opts->out, opts->overwrite);
        const sim::UnderwaterWorld world = opts->pool ? sim::UnderwaterWorld::pool(config.pool)
                                                      : sim::UnderwaterWorld::course(static_cast<std::uint64_t>(opts->course_seed), config.course);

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
        std::unique_ptr<link::VehiclePort> mav;
        std::unique_ptr<link::FrameServer> frames;
        try {
          mav = std::make_unique<link::VehiclePort>(link::resolve(mav_at), static_cast<std::uint8_t>(config.vehicle.system_id),
                                                    link::kMavCompIdAutopilot1, config.link);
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

        sim::VehicleSimulator simulator(config, world, *mav, *frames, sim::VehicleRunOptions{opts->duration_s, opts->wait_s});
        std::ofstream csv;
        if (!opts->out.empty()) {
          csv.open(fs::path(opts->out) / "trajectory.csv");
          if (!csv) throw UserError(kExitOutput, opts->out + "/trajectory.csv: cannot write");
          write_csv_header(csv, simulator.rov().thrusters().thrust.size());
          csv << std::setprecision(9);
        }
        const auto wall_start = std::chrono::steady_clock::now();
        while (auto row = simulator.step()) {
          if (csv.is_open()) write_csv_row(csv, *row);
        }
        const double wall_s = seconds_since(wall_start);

        const sim::SimulatedRov& rov = simulator.rov();
        const sim::VehicleRunTotals& totals = simulator.totals();
        const std::string outcome = sim::to_string(simulator.outcome());
        const Eigen::Vector3d at = simulator.centre_m();
        const auto parsers = mav->parsers().stats();
        nlohmann::json summary{
            {"outcome", outcome},
            {"scene", opts->pool ? nlohmann::json("pool") : nlohmann::json({{"course_seed", opts->course_seed}})},
            {"frames", totals.frames},
            {"time_s", rov.time_s()},
            {"wall_time_s", wall_s},
            {"distance_m", totals.distance_m},
            {"min_clearance_m", totals.min_clearance_m},
            {"final_position_m", {at.x(), at.y(), at.z()}},
            {"goal_m", {world.goal_m.x(), world.goal_m.y(), world.goal_m.z()}},
            {"distance_to_goal_m", simulator.distance_to_goal_m()},
            {"pilot_inputs", rov.pilot_inputs()},
            {"frames_without_input", totals.frames_without_input},
            {"failsafe_trips", rov.failsafe_trips()},
            {"failsafe", {{"timeout_s", config.vehicle.failsafe_timeout_s},
                          {"last_input_s", optional_time(rov.last_input_s())},
                          {"last_trip_s", optional_time(rov.last_failsafe_trip_s())},
                          {"active_at_end", rov.failsafe_active()},
                          {"thrust_neutral_at_end", simulator.thrust_neutral()}}},
            {"mavlink", {{"frames_ok", parsers.parser.frames_ok},
                         {"crc_errors", parsers.parser.crc_errors},
                         {"dropped", parsers.parser.frames_dropped()},
                         {"discarded_bytes", parsers.parser.discarded_bytes},
                         {"sequence_gaps", parsers.parser.sequence_gaps},
                         {"datagrams", parsers.datagrams},
                         {"senders_seen", parsers.senders_seen},
                         {"senders_evicted", parsers.evictions},
                         {"verified_senders", mav->parsers().verified_senders().size()},
                         {"heartbeats_sent", totals.heartbeats_sent}}},
            {"frame_server", {{"sent", frames->stats().frames_sent},
                              {"dropped", frames->stats().frames_dropped},
                              {"stalls", frames->stats().stalls},
                              {"clients_accepted", frames->stats().clients_accepted},
                              {"disconnects", frames->stats().disconnects},
                              {"connected_at_end", frames->has_client()}}}};
        if (totals.collision_at_m) {
          double d = 0.0;
          const Eigen::Vector3d& c = *totals.collision_at_m;
          const int nearest = world.nearest(c, &d);
          summary["collision"] = {{"time_s", totals.collision_time_s},
                                  {"position_m", {c.x(), c.y(), c.z()}},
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
        std::cerr << "sim vehicle: " << outcome << " after " << rov.time_s() << " s simulated (" << totals.frames
                  << " frames, " << frames->stats().frames_sent << " served, " << wall_s << " s wall), distance "
                  << totals.distance_m << " m, min clearance " << totals.min_clearance_m << " m, " << rov.pilot_inputs()
                  << " pilot inputs, " << rov.failsafe_trips() << " failsafe trips" << std::endl;
        return kExitOk;
      };
    },
    "sim");

}  // namespace
}  // namespace tidewatch::cli
