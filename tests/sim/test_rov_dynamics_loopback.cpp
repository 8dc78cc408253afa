// `tidewatch sim vehicle` end to end over loopback: the test is the controller. It receives the camera
// frames over TCP and flies the vehicle with MAVLink over UDP (VehicleLink), as `tidewatch avoid` would.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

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

std::vector<std::vector<double>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

/// Flies one run: for each frame received, sends `setpoints` while `frame < stop_after_frames`.
FlightResult fly(const std::vector<std::string>& scene, const Setpoints& u, int stop_after_frames,
                 double duration_s, double wait_s, const fs::path& out) {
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
  FrameClient frames(parse_endpoint("tcp:127.0.0.1:" + std::to_string(tcp), "tcp"), 20.0);
  VehicleLink link = VehicleLink::open_udp("udp:127.0.0.1:" + std::to_string(udp));
  try {
    while (auto f = frames.receive(20.0)) {
      EXPECT_EQ(f->index, static_cast<std::uint32_t>(run.frames_received));
      EXPECT_EQ(f->image.cols, 96);
      EXPECT_EQ(f->image.rows, 54);
      if (run.frames_received < stop_after_frames) link.send_setpoints(f->time_s, u);
      link.poll();
      ++run.frames_received;
    }
  } catch (const LinkError&) {
    // the simulator ended the run and closed the frame connection
  }
  run.link_heartbeats = link.stats().vehicle_heartbeats;
  EXPECT_EQ(sim.wait(), 0);
  std::ifstream js(out / "summary.json");
  EXPECT_TRUE(js.good()) << "no summary.json in " << out;
  if (js) run.summary = nlohmann::json::parse(js);
  run.rows = read_csv(out / "trajectory.csv");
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
                               {1.0, 0.0, 0.0}, 1 << 30, 60.0, 5.0, out);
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

TEST_F(SimVehicle, StoppedLinkTripsTheFailsafeAndTheVehicleStops) {
  // In the pool (nothing to hit for the first metre): forward for 10 frames (1 s), then only frames are read.
  const FlightResult r = fly({"--pool", "--set", "pool.radius_m=6", "--set", "pool.depth_m=2", "--set", "pool.cones=0"}, {0.6, 0.0, 0.0}, 10, 8.0, 1.0, dir_);
  ASSERT_FALSE(r.summary.is_null());
  EXPECT_EQ(r.summary["outcome"], "timeout") << r.summary.dump(2);
  EXPECT_EQ(r.summary["pilot_inputs"].get<int>(), 10);
  EXPECT_EQ(r.summary["failsafe_trips"].get<int>(), 1);
  ASSERT_GE(r.rows.size(), 70u);
  const double peak = r.rows[10][6];
  EXPECT_GT(peak, 0.2);
  // failsafe column: off while commanded, on from 0.5 s after the last command
  EXPECT_EQ(r.rows[9][11], 0.0);
  EXPECT_EQ(r.rows[16][11], 1.0);
  EXPECT_LT(r.rows.back()[6], 0.01) << "still moving 6.5 s after the failsafe";
}

}  // namespace
}  // namespace tidewatch::link
