// `tidewatch sim vehicle` end to end over loopback: the test is the controller. It receives the camera
// frames over TCP and flies the vehicle with MAVLink over UDP (VehicleLink), as `tidewatch avoid` would.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <optional>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "support/csv_rows.hpp"
#include "tidewatch/link/frame_transport.hpp"
#include "tidewatch/link/udp.hpp"
#include "tidewatch/link/vehicle_link.hpp"

extern char** environ;

namespace tidewatch::link {
namespace {

namespace fs = std::filesystem;

std::uint16_t free_udp_port() {
  UdpSocket s(SocketAddress{0x7F000001u, 0});
  return s.local_address().port;
}
std::uint16_t free_tcp_port() {
  FrameServer s(parse_endpoint("tcp:127.0.0.1:0", "tcp", true));
  return s.local_address().port;
}

/// The simulator as a child process.
class SimProcess {
 public:
  explicit SimProcess(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(TIDEWATCH_CLI_PATH));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, TIDEWATCH_CLI_PATH, nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~SimProcess() {
    if (pid_ > 0 && !waited_) {
      ::kill(pid_, SIGTERM);
      wait();
    }
  }
  bool started() const { return pid_ > 0; }
  /// Exit status, waiting at most timeout_s (-1 if it did not exit).
  int wait(double timeout_s = 60.0) {
    const auto t0 = std::chrono::steady_clock::now();
    while (true) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        waited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
      }
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

 private:
  pid_t pid_ = -1;
  bool waited_ = false;
};

struct FlightResult {
  nlohmann::json summary;
  std::vector<std::vector<double>> rows;  ///< trajectory.csv
  int frames_received = 0;
  std::uint64_t link_heartbeats = 0;
};


// trajectory.csv columns
constexpr std::size_t kColTime = 1, kColSurge = 6, kColFailsafe = 11, kColSurgeSetpoint = 12, kColInput = 17, kColThrust = 18;

/// What the test, as the controller, does.
struct Controller {
  Setpoints u{1.0, 0.0, 0.0};
  int command_frames = 1 << 30;  ///< frames answered with `u`
  /// After command_frames: keep reading frames without answering, close the connection and the link
  /// (a killed controller), or stop reading and answering with the connection open (a stopped one).
  enum class Then { kKeepReading, kClose, kFreeze } then = Then::kKeepReading;
  /// Another sender floods the vehicle with header-only datagrams, 4 right before each pilot input: the
  /// worst case for a parser shared by all senders, which would hold that input inside their bogus
  /// 267-byte frames until about 26 more such datagrams arrived (6 frames later).
  bool flood = false;
  /// The surge command of frame k is 0.1 + 0.01 (k mod 50), so each frame's own command can be recognised.
  bool vary_surge = false;
};

double varied_surge(int k) { return 0.1 + 0.01 * (k % 50); }

const std::vector<std::uint8_t> kHeaderOnly{0xFD, 0xFF, 0x00, 0x00, 0x00, 0x01, 0x01, 69, 0x00, 0x00};

/// Flies one run against `tidewatch sim vehicle`, the test being the controller.
FlightResult fly(const std::vector<std::string>& scene, const Controller& c, double duration_s, double wait_s,
                 const fs::path& out, std::uint64_t* flood_sent = nullptr, std::uint64_t* flood_heard = nullptr) {
  const std::uint16_t udp = free_udp_port();
  const std::uint16_t tcp = free_tcp_port();
  std::vector<std::string> args = {"sim", "vehicle", "--listen", "udp:127.0.0.1:" + std::to_string(udp), "--frames",
                                   "tcp:127.0.0.1:" + std::to_string(tcp), "-o", out.string(), "--duration-s",
                                   std::to_string(duration_s), "--wait-s", std::to_string(wait_s), "--connect-timeout-s", "20",
                                   "--set", "render.width_px=96", "--set", "render.height_px=54", "--set",
                                   "render.particles=false", "--set", "vehicle.failsafe_timeout_s=0.5"};
  args.insert(args.end(), scene.begin(), scene.end());
  SimProcess sim(args);
  FlightResult run;
  if (!sim.started()) {
    ADD_FAILURE() << "cannot start " << TIDEWATCH_CLI_PATH;
    return run;
  }
  UdpSocket flooder(SocketAddress{0x7F000001u, 0});
  const SocketAddress vehicle{0x7F000001u, udp};
  auto frames = std::make_unique<FrameClient>(parse_endpoint("tcp:127.0.0.1:" + std::to_string(tcp), "tcp"), 20.0);
  auto link = std::make_unique<VehicleLink>(VehicleLink::open_udp("udp:127.0.0.1:" + std::to_string(udp)));
  try {
    while (auto f = frames->receive(20.0)) {
      EXPECT_EQ(f->index, static_cast<std::uint32_t>(run.frames_received));
      EXPECT_EQ(f->image.cols, 96);
      EXPECT_EQ(f->image.rows, 54);
      if (run.frames_received < c.command_frames) {
        if (c.flood) {
          for (int i = 0; i < 4; ++i) flooder.send_to(kHeaderOnly, vehicle);
        }
        Setpoints u = c.u;
        if (c.vary_surge) u.surge = varied_surge(run.frames_received);
        link->send_setpoints(f->time_s, u);
      }
      link->poll();
      ++run.frames_received;
      if (run.frames_received >= c.command_frames && c.then != Controller::Then::kKeepReading) break;
    }
  } catch (const LinkError&) {
    // the simulator ended the run and closed the frame connection
  }
  run.link_heartbeats = link->stats().vehicle_heartbeats;
  if (c.then == Controller::Then::kClose) {
    frames.reset();
    link.reset();
  }
  EXPECT_EQ(sim.wait(), 0);
  if (flood_sent) *flood_sent = flooder.stats().datagrams_sent;
  if (flood_heard) {
    while (flooder.receive(0.0)) ++*flood_heard;
  }
  std::ifstream js(out / "summary.json");
  EXPECT_TRUE(js.good()) << "no summary.json in " << out;
  if (js) run.summary = nlohmann::json::parse(js);
  run.rows = tidewatch::testing::read_csv_rows(out / "trajectory.csv");
  EXPECT_TRUE(fs::exists(out / "world.json"));
  return run;
}

class SimVehicle : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tidewatch-sim-vehicle-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

TEST_F(SimVehicle, GoingStraightOverLoopbackEndsInACollisionOrAtTheGoal) {
  // Short courses with one cross wall (its gap at a random y), flown straight ahead at full speed.
  int collisions = 0;
  for (int seed : {1, 2, 3, 4}) {
    const fs::path out = dir_ / std::to_string(seed);
    const FlightResult r = fly({"--course", std::to_string(seed), "--set", "course.length_m=12", "--set",
                                "course.walls_with_gaps=1", "--set", "course.dead_ends=0"},
                               Controller{}, 60.0, 5.0, out);
    ASSERT_FALSE(r.summary.is_null());
    const std::string outcome = r.summary["outcome"];
    EXPECT_TRUE(outcome == "collision" || outcome == "goal") << r.summary.dump(2);
    EXPECT_EQ(r.summary["frames"].get<int>(), r.frames_received);
    EXPECT_EQ(r.summary["pilot_inputs"].get<int>(), r.frames_received);  // one MANUAL_CONTROL per frame
    EXPECT_EQ(r.summary["failsafe_trips"].get<int>(), 0);
    EXPECT_EQ(r.summary["mavlink"]["dropped"].get<int>(), 0);
    ASSERT_EQ(static_cast<int>(r.rows.size()), r.frames_received);
    // Going straight: the track stays on the start line and moves forward.
    for (const auto& row : r.rows) EXPECT_NEAR(row[3], r.rows.front()[3], 1e-9);
    EXPECT_GT(r.rows.back()[2], 1.0);
    if (outcome == "collision") {
      ++collisions;
      ASSERT_TRUE(r.summary.contains("collision"));
      EXPECT_FALSE(r.summary["collision"]["with"].get<std::string>().empty());
      EXPECT_LE(r.rows.back()[10], 1e-6) << "clearance at the collision";
    } else {
      EXPECT_LE(r.summary["distance_to_goal_m"].get<double>(), 1.0);
    }
    EXPECT_GE(r.link_heartbeats, 1u) << "the vehicle's HEARTBEAT reached the controller";
  }
  EXPECT_GE(collisions, 1) << "going straight got through every course with a wall";
}

const std::vector<std::string> kPool = {"--pool", "--set", "pool.radius_m=6", "--set", "pool.depth_m=2", "--set", "pool.cones=0"};

/// The failsafe as ArduSub's: thrust on up to the timeout after the last pilot input, neutral from the
/// step after it to the end, the vehicle coasts to rest and the run ends as a failsafe.
void expect_failsafe_end(const FlightResult& r, int commanded) {
  ASSERT_FALSE(r.summary.is_null());
  EXPECT_EQ(r.summary["outcome"], "failsafe") << r.summary.dump(2);
  EXPECT_EQ(r.summary["pilot_inputs"].get<int>(), commanded);
  EXPECT_EQ(r.summary["failsafe_trips"].get<int>(), 1);
  const auto& fs = r.summary["failsafe"];
  ASSERT_TRUE(fs["last_input_s"].is_number() && fs["last_trip_s"].is_number()) << fs.dump();
  const double last_input = fs["last_input_s"], trip = fs["last_trip_s"];
  EXPECT_GT(trip - last_input, 0.5);
  EXPECT_LE(trip - last_input, 0.5 + 0.005 + 1e-9) << "tripped later than one step after the timeout";
  EXPECT_TRUE(fs["active_at_end"].get<bool>());
  EXPECT_TRUE(fs["thrust_neutral_at_end"].get<bool>());
  ASSERT_GT(r.rows.size(), static_cast<std::size_t>(commanded) + 5);
  EXPECT_GT(r.rows[static_cast<std::size_t>(commanded)][kColSurge], 0.2) << "the vehicle was not moving";
  for (const auto& row : r.rows) {
    const bool after_trip = row[kColTime] > trip + 0.1 - 1e-9;  // a full frame period after the trip
    if (after_trip) {
      EXPECT_EQ(row[kColFailsafe], 1.0) << "t = " << row[kColTime];
      for (std::size_t i = kColThrust; i < row.size(); ++i) EXPECT_EQ(row[i], 0.0) << "thrust at t = " << row[kColTime];
    } else if (row[kColTime] < last_input + 0.5 - 1e-6) {
      EXPECT_EQ(row[kColFailsafe], 0.0) << "t = " << row[kColTime];
    }
  }
  EXPECT_LT(std::abs(r.rows.back()[kColSurge]), 0.01) << "not at rest at the end";
}

TEST_F(SimVehicle, StoppedLinkTripsTheFailsafeAndTheVehicleStops) {
  // In the pool (nothing to hit for the first metre): forward for 10 frames (1 s), then only frames are read.
  Controller c;
  c.u = {0.6, 0.0, 0.0};
  c.command_frames = 10;
  const FlightResult r = fly(kPool, c, 30.0, 0.5, dir_);
  expect_failsafe_end(r, 10);
  EXPECT_EQ(r.summary["frame_server"]["disconnects"].get<int>(), 0);
  EXPECT_LT(r.summary["time_s"].get<double>(), 10.0) << "the run did not end at rest";
}

// A killed controller: its frame connection and its MAVLink stop at once. The vehicle flies on without
// frames to serve, trips its failsafe after the timeout and the run ends as a failsafe, not a disconnect.
TEST_F(SimVehicle, AKilledControllerTripsTheFailsafe) {
  Controller c;
  c.u = {0.8, 0.0, 0.0};
  c.command_frames = 12;
  c.then = Controller::Then::kClose;
  const FlightResult r = fly(kPool, c, 30.0, 0.5, dir_);
  expect_failsafe_end(r, 12);
  EXPECT_EQ(r.summary["frame_server"]["disconnects"].get<int>(), 1);
  EXPECT_FALSE(r.summary["frame_server"]["connected_at_end"].get<bool>());
  EXPECT_GT(r.summary["frames"].get<int>(), r.summary["frame_server"]["sent"].get<int>());
}

// A stopped controller (frozen: it neither reads nor answers, its connection stays open).
TEST_F(SimVehicle, AFrozenControllerTripsTheFailsafe) {
  Controller c;
  c.u = {0.8, 0.0, 0.0};
  c.command_frames = 12;
  c.then = Controller::Then::kFreeze;
  const FlightResult r = fly(kPool, c, 30.0, 0.3, dir_);
  expect_failsafe_end(r, 12);
  EXPECT_EQ(r.summary["frame_server"]["disconnects"].get<int>(), 0);
}

// A flood of header-only datagrams from other senders during the flight: every frame still gets its pilot
// input in time (a count, not a time), and the flooding senders never hear the vehicle.
TEST_F(SimVehicle, AFloodFromAnotherSenderDoesNotDelayThePilotInput) {
  // Across the pool at 0.1-0.6 of full surge until the goal or 30 s of simulated time.
  Controller c;
  c.flood = true;
  c.vary_surge = true;
  std::uint64_t flood_sent = 0, flood_heard = 0;
  const FlightResult r = fly(kPool, c, 30.0, 0.5, dir_, &flood_sent, &flood_heard);
  ASSERT_FALSE(r.summary.is_null());
  ASSERT_GE(r.frames_received, 50);
  EXPECT_EQ(flood_sent, 4u * static_cast<std::uint64_t>(r.frames_received));
  EXPECT_EQ(flood_heard, 0u) << "the vehicle answered a sender of garbage";
  int late = 0;
  for (const auto& row : r.rows) {
    // The command in force during frame k is the one sent for frame k, not an older one.
    late += std::abs(row[kColSurgeSetpoint] - varied_surge(static_cast<int>(row[0]))) > 1e-9;
  }
  EXPECT_EQ(late, 0) << "frames flown on an older command";
  EXPECT_EQ(r.summary["frames_without_input"].get<int>(), 0) << r.summary.dump(2);
  EXPECT_EQ(r.summary["pilot_inputs"].get<int>(), r.frames_received);
  EXPECT_GE(r.summary["mavlink"]["datagrams"].get<std::uint64_t>(), flood_sent) << r.summary.dump(2);
  EXPECT_EQ(r.summary["frames"].get<int>(), r.frames_received);
  EXPECT_GE(r.link_heartbeats, 1u) << "the controller did not hear the vehicle";
  EXPECT_EQ(r.summary["mavlink"]["verified_senders"].get<int>(), 1);
  EXPECT_EQ(r.summary["mavlink"]["senders_seen"].get<int>(), 2);
}

}  // namespace
}  // namespace tidewatch::link
