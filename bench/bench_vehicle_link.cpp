// The vehicle's end of the MAVLink link under a flood of garbage, side by side with no flood.
//   BM_SenderParsers/<kind>   parsing throughput of SenderParsers (one parser per sender) on 4 kB of
//                             random bytes, header-only datagrams (10 bytes each, claiming a 255-byte
//                             payload) or valid MANUAL_CONTROL frames, one datagram at a time
//   BM_Flight/flood:<rate>    a whole flight in one process: sim::VehicleSimulator (160x90 frames, the
//                             pool, 150 frames), a controller thread that answers every frame with one
//                             MANUAL_CONTROL (FrameClient + VehicleLink), and a third thread that sends
//                             header-only datagrams from its own socket at <rate> per second (0 = none)
//                             in bursts every millisecond. Counter frames_per_s = frames / wall time of
//                             the flight; pilot_late = frames without pilot input (must be 0).
// Run with --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians.
#include <benchmark/benchmark.h>

#include <atomic>
#include <memory>
#include <chrono>
#include <random>
#include <thread>
#include <vector>

#include "tidewatch/link/frame_transport.hpp"
#include "tidewatch/link/sender_parsers.hpp"
#include "tidewatch/link/vehicle_link.hpp"
#include "tidewatch/link/vehicle_port.hpp"
#include "tidewatch/sim/vehicle_simulator.hpp"

namespace {

namespace tl = tidewatch::link;
namespace ts = tidewatch::sim;
using Bytes = std::vector<std::uint8_t>;

const Bytes kHeaderOnly{0xFD, 0xFF, 0x00, 0x00, 0x00, 0x01, 0x01, 69, 0x00, 0x00};

std::vector<Bytes> datagrams_of(int kind) {
  std::vector<Bytes> out;
  if (kind == 0) {  // random bytes, 4 kB datagrams
    std::mt19937 rng(1);
    for (int i = 0; i < 16; ++i) {
      Bytes b(4096);
      for (auto& x : b) x = static_cast<std::uint8_t>(rng());
      out.push_back(b);
    }
  } else if (kind == 1) {
    out.assign(64, kHeaderOnly);
  } else {
    tl::FrameEncoder enc(255, 190);
    tl::ManualControl m;
    m.x = 300;
    m.z = 500;
    m.target = 1;
    for (int i = 0; i < 64; ++i) out.push_back(enc.encode(m));
  }
  return out;
}

void BM_SenderParsers(benchmark::State& state) {
  const std::vector<Bytes> input = datagrams_of(static_cast<int>(state.range(0)));
  tl::SenderParsers parsers;
  const tl::SocketAddress from{0x7F000001u, 5000};
  std::size_t bytes = 0, datagrams = 0, frames = 0;
  for (auto _ : state) {
    for (const Bytes& d : input) {
      frames += parsers.push(from, d).size();
      bytes += d.size();
      ++datagrams;
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
  state.counters["datagrams_per_s"] = benchmark::Counter(static_cast<double>(datagrams), benchmark::Counter::kIsRate);
  state.counters["frames"] = static_cast<double>(frames);
}
BENCHMARK(BM_SenderParsers)->Arg(0)->Arg(1)->Arg(2)->ArgName("garbage0_headers1_valid2");

/// Sends header-only datagrams to `to` at `rate` per second until stopped.
class Flood {
 public:
  Flood(tl::SocketAddress to, int rate) : socket_(tl::SocketAddress{0x7F000001u, 0}) {
    if (rate <= 0) return;
    thread_ = std::thread([this, to, rate] {
      const auto t0 = std::chrono::steady_clock::now();
      std::uint64_t sent = 0;
      while (!stop_) {
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        while (sent < static_cast<std::uint64_t>(t * rate)) {
          socket_.send_to(kHeaderOnly, to);
          ++sent;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      sent_ = sent;
    });
  }
  ~Flood() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::uint64_t stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    return sent_;
  }

 private:
  tl::UdpSocket socket_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> sent_{0};
  std::thread thread_;
};

void BM_Flight(benchmark::State& state) {
  const int rate = static_cast<int>(state.range(0));
  ts::VehicleSimulatorConfig config;
  config.render.width_px = 160;
  config.render.height_px = 90;
  config.render.particles = false;
  config.pool.radius_m = 6.0;
  config.pool.depth_m = 2.0;
  config.pool.cones = 0;
  config.goal_radius_m = 0.05;
  const ts::UnderwaterWorld world = ts::UnderwaterWorld::pool(config.pool);
  double frames = 0.0, seconds = 0.0, late = 0.0, flood = 0.0;
  for (auto _ : state) {
    tl::VehiclePort port(tl::SocketAddress{0x7F000001u, 0}, 1, tl::kMavCompIdAutopilot1, config.link);
    auto server = std::make_unique<tl::FrameServer>(tl::parse_endpoint("tcp:127.0.0.1:0", "tcp", true));
    const tl::SocketAddress mav = port.local_address();
    const std::uint16_t tcp = server->local_address().port;
    Flood flooder(mav, rate);
    std::thread controller([mav, tcp] {
      tl::FrameClient client(tl::parse_endpoint("tcp:127.0.0.1:" + std::to_string(tcp), "tcp"), 10.0);
      tl::VehicleLink link = tl::VehicleLink::open_udp("udp:" + mav.to_string());
      try {
        while (auto f = client.receive(10.0)) link.send_setpoints(f->time_s, {0.0, 0.3, 0.0});  // turning on the spot
      } catch (const tl::LinkError&) {
        // the flight ended
      }
    });
    server->wait_for_client(10.0);
    const auto t0 = std::chrono::steady_clock::now();
    std::uint64_t n = 0;
    {
      ts::VehicleSimulator sim(config, world, port, *server, ts::VehicleRunOptions{15.0, 1.0});
      while (sim.step()) ++n;
      late += static_cast<double>(sim.totals().frames_without_input);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.SetIterationTime(wall);
    frames += static_cast<double>(n);
    seconds += wall;
    flood += static_cast<double>(flooder.stop());
    server.reset();  // closes the connection: the controller's receive ends
    controller.join();
  }
  state.counters["frames_per_s"] = frames / seconds;
  state.counters["pilot_late"] = late;
  state.counters["flood_datagrams"] = flood;
}
BENCHMARK(BM_Flight)->Arg(0)->Arg(200)->Arg(20000)->ArgName("flood")->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
