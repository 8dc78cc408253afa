// `tidewatch avoid --mavlink` flying `tidewatch sim vehicle` through the fault proxy of
// tests/support/link_faults.hpp: the flight keeps going at 20% loss (with duplication, reordering, delay
// and corruption on top), and a controller that is killed or stopped (SIGKILL, SIGSTOP) trips the
// vehicle's pilot-input failsafe within its timeout, with thrust neutral, reported as a failsafe.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/child_process.hpp"
#include "support/csv_rows.hpp"
#include "support/cli_run.hpp"
#include "support/link_faults.hpp"
#include "tidewatch/link/frame_transport.hpp"
#include "tidewatch/link/udp.hpp"

namespace {
namespace fs = std::filesystem;
namespace tl = tidewatch::link;
using tidewatch::testing::ChildProcess;
using tidewatch::testing::LinkFaultRates;
using tidewatch::testing::UdpFaultProxy;

constexpr std::uint32_t kLoopback = 0x7F000001u;

std::uint16_t free_udp_port() { return tl::UdpSocket(tl::SocketAddress{kLoopback, 0}).local_address().port; }
std::uint16_t free_tcp_port() { return tl::FrameServer(tl::parse_endpoint("tcp:127.0.0.1:0", "tcp", true)).local_address().port; }

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}


// trajectory.csv columns
constexpr std::size_t kColTime = 1, kColSurge = 6, kColFailsafe = 11, kColThrust = 18;

class LinkFaultsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tidewatch::testing::fresh_temp_dir(std::string("faults_") +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// The simulated vehicle on course 3 at 160x90, listening on mav_port_ / tcp_port_.
  std::unique_ptr<ChildProcess> start_vehicle(double duration_s, double wait_s, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {"sim", "vehicle", "--listen", "udp:127.0.0.1:" + std::to_string(mav_port_),
                                     "--frames", "tcp:127.0.0.1:" + std::to_string(tcp_port_), "--course", "3",
                                     "--duration-s", std::to_string(duration_s), "--wait-s", std::to_string(wait_s),
                                     "--connect-timeout-s", "30", "-o", (dir_ / "vehicle").string(),
                                     "--set", "render.width_px=160", "--set", "render.height_px=90",
                                     "--set", "render.particles=false"};
    args.insert(args.end(), extra.begin(), extra.end());
    return std::make_unique<ChildProcess>(args, (dir_ / "vehicle.log").string());
  }
  /// `tidewatch avoid` on the vehicle's frames, commanding it through `mavlink`.
  std::unique_ptr<ChildProcess> start_avoid(const std::string& mavlink) {
    return std::make_unique<ChildProcess>(
        std::vector<std::string>{"avoid", "tcp:127.0.0.1:" + std::to_string(tcp_port_), "--no-video", "-q", "--mavlink",
                                 mavlink, "-o", (dir_ / "avoid").string()},
        (dir_ / "avoid.log").string());
  }

  fs::path dir_;
  std::uint16_t mav_port_ = free_udp_port();
  std::uint16_t tcp_port_ = free_tcp_port();
};

TEST_F(LinkFaultsCli, TheFlightKeepsGoingAtTwentyPercentLoss) {
  LinkFaultRates up;  // controller -> vehicle
  up.loss = 0.2;
  up.duplicate = up.reorder = up.delay = up.corrupt = 0.05;
  up.delay_s = 0.03;
  up.seed = 20;
  LinkFaultRates down = up;  // the vehicle's HEARTBEATs back
  down.seed = 21;
  UdpFaultProxy proxy(tl::SocketAddress{kLoopback, mav_port_}, up, down);
  auto vehicle = start_vehicle(4.0, 0.3);
  ASSERT_TRUE(vehicle->started());
  auto avoid = start_avoid(proxy.endpoint());
  ASSERT_TRUE(avoid->started());
  ASSERT_EQ(vehicle->wait(90.0), 0) << vehicle->log();
  ASSERT_EQ(avoid->wait(30.0), 0) << avoid->log();

  const auto v = read_json(dir_ / "vehicle" / "summary.json");
  const auto a = read_json(dir_ / "avoid" / "summary.json");
  const int frames = v["frames"].get<int>();
  EXPECT_EQ(v["outcome"], "timeout") << v.dump(2);  // 4 s flown: course 3 has nothing in the way that early
  EXPECT_EQ(frames, 40);
  EXPECT_EQ(v["failsafe_trips"].get<int>(), 0) << "the vehicle's failsafe tripped: the flight stopped";
  EXPECT_EQ(a["frames"].get<int>(), v["frame_server"]["sent"].get<int>());
  EXPECT_GT(v["distance_m"].get<double>(), 0.3) << v.dump(2);
  // The loss happened, and most commands still arrived.
  const auto counts = proxy.to_upstream();
  EXPECT_GT(counts.lost, 0u);
  const int without = v["frames_without_input"].get<int>();
  EXPECT_GE(without, 1) << v.dump(2);
  EXPECT_LE(without, frames / 2) << v.dump(2);
  EXPECT_GE(v["pilot_inputs"].get<int>(), frames / 2);
  if (counts.corrupted > 0) {
    EXPECT_GT(v["mavlink"]["dropped"].get<int>() + v["mavlink"]["discarded_bytes"].get<int>(), 0) << v.dump(2);
  }
  EXPECT_GE(a["mavlink"]["vehicle_heartbeats"].get<int>(), 1) << "no vehicle HEARTBEAT came back through the proxy";
}

/// The vehicle was flown, then its pilot input stopped: the failsafe tripped once, between the timeout
/// and one integration step (5 ms) after it, every thruster is neutral from the next frame on, the
/// vehicle came to rest and the run ended as a failsafe.
void expect_failsafe(const fs::path& vehicle_dir, double timeout_s) {
  const auto v = read_json(vehicle_dir / "summary.json");
  EXPECT_EQ(v["outcome"], "failsafe") << v.dump(2);
  EXPECT_EQ(v["failsafe_trips"].get<int>(), 1) << v.dump(2);
  EXPECT_GT(v["pilot_inputs"].get<int>(), 0);
  const auto& f = v["failsafe"];
  ASSERT_TRUE(f["last_input_s"].is_number() && f["last_trip_s"].is_number()) << f.dump();
  const double last_input = f["last_input_s"], trip = f["last_trip_s"];
  EXPECT_GT(trip - last_input, timeout_s);
  EXPECT_LE(trip - last_input, timeout_s + 0.005 + 1e-9);
  EXPECT_TRUE(f["thrust_neutral_at_end"].get<bool>());
  const auto rows = tidewatch::testing::read_csv_rows(vehicle_dir / "trajectory.csv");
  ASSERT_FALSE(rows.empty());
  bool thrust_before = false;
  for (const auto& row : rows) {
    bool neutral = true;
    for (std::size_t i = kColThrust; i < row.size(); ++i) neutral = neutral && row[i] == 0.0;
    if (row[kColTime] > trip + 0.1 - 1e-9) {
      EXPECT_EQ(row[kColFailsafe], 1.0) << "t = " << row[kColTime];
      EXPECT_TRUE(neutral) << "thrust at t = " << row[kColTime];
    } else if (row[kColTime] <= last_input) {
      thrust_before = thrust_before || !neutral;
    }
  }
  EXPECT_TRUE(thrust_before) << "the controller never commanded any thrust";
  EXPECT_LT(std::abs(rows.back()[kColSurge]), 0.01) << "not at rest at the end";
}

/// Flies the vehicle with `avoid` through a fault-free proxy (which counts avoid's datagrams) until avoid
/// has sent `datagrams`, then sends `sig` to avoid.
void fly_then_signal(std::unique_ptr<ChildProcess>& vehicle, std::unique_ptr<ChildProcess>& avoid, UdpFaultProxy& proxy,
                     std::uint64_t datagrams, int sig) {
  ASSERT_TRUE(vehicle->started());
  ASSERT_TRUE(avoid->started());
  const auto t0 = std::chrono::steady_clock::now();
  while (proxy.to_upstream().in < datagrams) {
    ASSERT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 60.0)
        << "avoid sent only " << proxy.to_upstream().in << " datagrams\n" << avoid->log() << vehicle->log();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  avoid->signal(sig);
}

TEST_F(LinkFaultsCli, AKilledControllerTripsTheVehicleFailsafe) {
  UdpFaultProxy proxy(tl::SocketAddress{kLoopback, mav_port_}, LinkFaultRates{});
  auto vehicle = start_vehicle(30.0, 0.3, {"--set", "vehicle.failsafe_timeout_s=1.0"});
  auto avoid = start_avoid(proxy.endpoint());
  fly_then_signal(vehicle, avoid, proxy, 12, SIGKILL);
  EXPECT_EQ(avoid->wait(10.0), 128 + SIGKILL);
  ASSERT_EQ(vehicle->wait(60.0), 0) << vehicle->log();
  expect_failsafe(dir_ / "vehicle", 1.0);
  const auto v = read_json(dir_ / "vehicle" / "summary.json");
  EXPECT_EQ(v["frame_server"]["disconnects"].get<int>(), 1) << v.dump(2);
}

TEST_F(LinkFaultsCli, AStoppedControllerTripsTheVehicleFailsafe) {
  UdpFaultProxy proxy(tl::SocketAddress{kLoopback, mav_port_}, LinkFaultRates{});
  auto vehicle = start_vehicle(30.0, 0.3, {"--set", "vehicle.failsafe_timeout_s=1.0"});
  auto avoid = start_avoid(proxy.endpoint());
  fly_then_signal(vehicle, avoid, proxy, 12, SIGSTOP);
  ASSERT_EQ(vehicle->wait(60.0), 0) << vehicle->log();
  expect_failsafe(dir_ / "vehicle", 1.0);
  const auto v = read_json(dir_ / "vehicle" / "summary.json");
  EXPECT_EQ(v["frame_server"]["disconnects"].get<int>(), 0) << "a stopped controller is still connected";
  avoid->signal(SIGKILL);  // (the destructor would too)
}

}  // namespace
