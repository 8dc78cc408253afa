// `tidewatch avoid --mavlink`: the setpoints reach a vehicle as MAVLink 2 datagrams, the link never blocks
// the frame loop, and the commands at the ends of a run (and for untrusted frames) are neutral. The
// datagrams are decoded with the project's parser, which tests/link checks against node-mavlink.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "support/cli_run.hpp"
#include "tidewatch/link/mavlink.hpp"
#include "tidewatch/link/udp.hpp"

namespace {
namespace fs = std::filesystem;
namespace tl = tidewatch::link;

using tidewatch::testing::run_cli;

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class AvoidMavlink : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tidewatch::testing::fresh_temp_dir(std::string("mavlink_") +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AvoidMavlink, BadEndpointIsAUsageError) {
  for (const std::string bad : {"tcp:127.0.0.1:14550", "udp:127.0.0.1", "udp:127.0.0.1:99999", "udp:no.such.host.invalid:5"}) {
    const auto r = run_cli("avoid synthetic --frames 2 --no-video -q --mavlink " + bad + " -o " + (dir_ / "o").string());
    EXPECT_EQ(r.code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("--mavlink"), std::string::npos) << r.output;
  }
}

// Nobody listens: sends fail or vanish, but the run finishes and counts what it sent.
TEST_F(AvoidMavlink, NoListenerDoesNotBlockTheFrameLoop) {
  tl::UdpSocket probe;  // an ephemeral port that is then closed: nothing listens there
  const int port = probe.local_address().port;
  probe = tl::UdpSocket{};
  const auto r = run_cli("avoid synthetic:2 --frames 8 --no-video -q --mavlink udp:127.0.0.1:" + std::to_string(port) +
                     " -o " + (dir_ / "o").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = read_json(dir_ / "o" / "summary.json");
  EXPECT_EQ(summary["frames"].get<int>(), 8);
  const auto& m = summary["mavlink"];
  EXPECT_GE(m["heartbeats_sent"].get<int>(), 1);
  // One per frame, the neutral command before the first frame, and the final neutral command after the
  // last (VehicleLink::stop_neutral: final_neutral_copies = 3 copies).
  EXPECT_EQ(m["manual_control_sent"].get<int>() + m["send_errors"].get<int>() + m["dropped_would_block"].get<int>(),
            8 + 1 + 3)
      << m.dump();
}

// A listening "vehicle": every frame's command arrives as one MANUAL_CONTROL, the first and the final
// three (stop_neutral's copies) are neutral (x = 0, z = 500, r = 0), and the others agree with the
// setpoints in frames.jsonl.
TEST_F(AvoidMavlink, ManualControlPerFrameMatchesTheSetpoints) {
  tl::UdpSocket vehicle(tl::SocketAddress{0x7F000001u, 0});
  const int port = vehicle.local_address().port;
  const int frames = 12;
  const auto r = run_cli("avoid synthetic:3 --frames " + std::to_string(frames) + " --no-video -q --mavlink udp:127.0.0.1:" +
                     std::to_string(port) + " -o " + (dir_ / "o").string());
  ASSERT_EQ(r.code, 0) << r.output;

  tl::FrameParser parser;
  std::vector<tl::ManualControl> controls;
  int heartbeats = 0;
  while (auto d = vehicle.receive(0.2)) {
    for (const auto& f : parser.push(d->bytes)) {
      if (auto mc = tl::decode<tl::ManualControl>(f)) controls.push_back(*mc);
      if (tl::decode<tl::Heartbeat>(f)) ++heartbeats;
    }
  }
  EXPECT_EQ(parser.stats().frames_dropped(), 0u);
  EXPECT_GE(heartbeats, 1);
  ASSERT_EQ(static_cast<int>(controls.size()), 1 + frames + 3);
  for (const auto* c : {&controls.front(), &controls[controls.size() - 3], &controls[controls.size() - 2], &controls.back()}) {
    EXPECT_EQ(c->x, 0);
    EXPECT_EQ(c->z, 500);
    EXPECT_EQ(c->r, 0);
  }
  std::ifstream in(dir_ / "o" / "frames.jsonl");
  std::string line;
  int i = 1, moving = 0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    ASSERT_LT(i, static_cast<int>(controls.size()) - 3);
    const auto& c = controls[static_cast<std::size_t>(i)];
    const auto& sp = j["setpoints"];
    const auto unit = [&](const char* key) { return std::clamp(sp[key].get<double>(), -1.0, 1.0); };
    // ArduSub axes: x = 1000 u_s, r = 1000 u_y, z = 500 + 500 u_h (rounded), setpoints saturated to [-1, 1].
    EXPECT_NEAR(c.x, 1000.0 * unit("u_s"), 1.0) << "frame " << i - 1;
    EXPECT_NEAR(c.r, 1000.0 * unit("u_y"), 1.0) << "frame " << i - 1;
    EXPECT_NEAR(c.z, 500.0 + 500.0 * unit("u_h"), 1.0) << "frame " << i - 1;
    moving += c.x != 0;
    ++i;
  }
  EXPECT_EQ(i, frames + 1);
  EXPECT_GT(moving, 0) << "the synthetic stream should give some forward command";
}

// The loop closed over loopback through two processes: the simulated vehicle serves frames over TCP and
// flies on the MANUAL_CONTROL that `avoid` sends.
TEST_F(AvoidMavlink, FliesTheSimulatedVehicle) {
  tl::UdpSocket probe(tl::SocketAddress{0x7F000001u, 0});
  const int port = probe.local_address().port;
  probe = tl::UdpSocket{};
  const std::string ep = "127.0.0.1:" + std::to_string(port);
  const std::string vehicle_cmd = std::string(TIDEWATCH_CLI_PATH) + " sim vehicle --listen udp:" + ep +
                                  " --course 3 --duration-s 4 --connect-timeout-s 20 --overwrite -o " +
                                  (dir_ / "vehicle").string() +
                                  " --set render.width_px=160 --set render.height_px=90 --set render.particles=false > " +
                                  (dir_ / "vehicle.log").string() + " 2>&1 &";
  ASSERT_EQ(std::system(vehicle_cmd.c_str()), 0);
  ::usleep(300000);  // let the vehicle bind its sockets
  const auto r = run_cli("avoid tcp:127.0.0.1:" + std::to_string(port + 1) + " --no-video -q --mavlink udp:" + ep + " -o " +
                     (dir_ / "avoid").string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (int i = 0; i < 100 && !fs::exists(dir_ / "vehicle" / "summary.json"); ++i) ::usleep(100000);
  ASSERT_TRUE(fs::exists(dir_ / "vehicle" / "summary.json"));
  const auto v = read_json(dir_ / "vehicle" / "summary.json");
  const auto a = read_json(dir_ / "avoid" / "summary.json");
  const int served = v["frames"].get<int>();
  EXPECT_GE(served, 30);  // 4 s at 10 Hz, unless it collided first
  EXPECT_EQ(a["frames"].get<int>(), served);
  EXPECT_GE(v["pilot_inputs"].get<int>(), served - 1);
  EXPECT_GT(v["distance_m"].get<double>(), 0.3) << v.dump(2);
}

}  // namespace
