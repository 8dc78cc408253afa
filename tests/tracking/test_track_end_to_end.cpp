// End to end: a seeded synthetic sequence (tidewatch sim maritime) through `tidewatch track` and
// `tidewatch eval`; the tracks are checked against the renderer's ground truth (not against recorded
// output of the tracker): structure of tracks.jsonl, id bookkeeping, and a near obstacle followed by
// one stable id once promoted.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "tidewatch/eval/protocol.hpp"
#include "tidewatch/io/stereo_sequence.hpp"
#include "tidewatch/sim/maritime_truth.hpp"

namespace tidewatch {
namespace {

namespace fs = std::filesystem;

int run(const std::string& cmd) { return std::system((cmd + " > /dev/null 2>&1").c_str()); }

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class TrackEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("tidewatch_track_e2e_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    const std::string cli = TIDEWATCH_CLI_PATH;
    ok_ = run(cli + " sim maritime -o " + (*dir_ / "seq").string() +
              " --frames 20 --seed 11 --scenario open -q --set camera.width_px=640 --set camera.height_px=480") == 0 &&
          run(cli + " track " + (*dir_ / "seq").string() + " -o " + (*dir_ / "out").string() + " -q") == 0;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
  static bool ok_;
};
fs::path* TrackEndToEnd::dir_ = nullptr;
bool TrackEndToEnd::ok_ = false;

TEST_F(TrackEndToEnd, WritesOneWellFormedLinePerFrameWithConsistentIds) {
  ASSERT_TRUE(ok_) << "sim maritime or track failed in " << dir_->string();
  ASSERT_GT(fs::file_size(*dir_ / "out" / "annotated.mp4"), 1000u);
  std::ifstream in(*dir_ / "out" / "tracks.jsonl");
  std::string line;
  int frame = 0;
  std::set<int> dropped;
  int max_id = 0;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    EXPECT_EQ(j.at("frame").get<int>(), frame);
    std::set<int> ids;
    for (const auto& t : j.at("tracks")) {
      const int id = t.at("id").get<int>();
      EXPECT_TRUE(ids.insert(id).second) << "id " << id << " twice in frame " << frame;
      EXPECT_EQ(dropped.count(id), 0u) << "dropped id " << id << " came back";
      const std::string state = t.at("state");
      EXPECT_TRUE(state == "potential" || state == "tracked" || state == "lost") << state;
      EXPECT_EQ(t.at("centre_m").size(), 3u);
      EXPECT_EQ(t.at("box_px").size(), 4u);
      EXPECT_FALSE(t.at("fingerprint").empty());
      EXPECT_GE(t.at("age").get<int>(), t.at("hits").get<int>());
      if (state == "tracked") {
        EXPECT_GE(t.at("hits").get<int>(), 5);
      }
      if (id > max_id) {
        EXPECT_EQ(t.at("age").get<int>(), 1) << "a new id must be a new object";
        max_id = id;
      }
    }
    for (int id : j.at("dropped_ids")) dropped.insert(id);
    ++frame;
  }
  EXPECT_EQ(frame, 20);
}

TEST_F(TrackEndToEnd, NearObstacleKeepsOneIdOncePromoted) {
  ASSERT_TRUE(ok_);
  const io::StereoSequence seq = io::StereoSequence::open((*dir_ / "seq").string());
  std::ifstream in(*dir_ / "out" / "tracks.jsonl");
  std::string line;
  // Ground-truth id -> (frames present at 3-8 m after promotion, frames covered, ids covering it).
  std::map<int, int> present, covered;
  std::map<int, std::map<int, int>> ids;
  for (int i = 0; std::getline(in, line); ++i) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (i < 5) continue;  // promotion needs 5 consecutive detections
    const sim::MaritimeFrameTruth truth = sim::read_maritime_truth(seq.ground_truth_path(i));
    for (const auto& o : truth.obstacles) {
      // Buoys and boats well inside the stereo range; 24 cm swimmers are at the detector's limit at
      // 640x480 (the detector itself is tested in tests/surface).
      if (o.kind == "swimmer" || o.nearest_m < 3.0 || o.nearest_m > 8.0 || o.truncated) continue;
      ++present[o.id];
      double best = 0.0;
      int best_id = -1;
      for (const auto& t : j.at("tracks")) {
        if (t.at("state") != "tracked") continue;
        const auto b = t.at("box_px");
        const double iou = eval::box_iou(o.box_px, cv::Rect2d(b[0], b[1], b[2], b[3]));
        if (iou > best) {
          best = iou;
          best_id = t.at("id");
        }
      }
      if (best >= 0.3) {
        ++covered[o.id];
        ++ids[o.id][best_id];
      }
    }
  }
  int checked = 0;
  for (const auto& [gt, n] : present) {
    if (n < 10) continue;  // only obstacles near for most of the sequence
    ++checked;
    EXPECT_GE(covered[gt], 0.8 * n) << "ground-truth obstacle " << gt << " covered in " << covered[gt] << " of " << n;
    int dominant = 0;
    for (const auto& [id, c] : ids[gt]) dominant = std::max(dominant, c);
    EXPECT_GE(dominant, 0.9 * covered[gt]) << "ground-truth obstacle " << gt << " changed id";
  }
  EXPECT_GE(checked, 1) << "the seeded sequence should have an obstacle at 3-8 m";
}

TEST_F(TrackEndToEnd, EvalPrintsTable1Rows) {
  ASSERT_TRUE(ok_);
  const fs::path out = *dir_ / "eval";
  ASSERT_EQ(run(std::string(TIDEWATCH_CLI_PATH) + " eval --table1 " + (*dir_ / "seq").string() + " -q -o " + out.string()), 0);
  const std::string md = read_text(out / "table1.md");
  for (const char* row : {"| detections |", "| Munkres algorithm (α = 1) |", "| Munkres+depth fingerprint |",
                          "| + Kalman prediction |", "| + ego-motion (IMU yaw) |"}) {
    EXPECT_NE(md.find(row), std::string::npos) << row << " missing in\n" << md;
  }
  EXPECT_NE(md.find("Sequences with obstacles: 1; without obstacles: 0"), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(out / "sequences.csv"));
  EXPECT_TRUE(fs::exists(out / "fp_per_frame_seq.png"));
  // Bad input: clear failure, not a crash.
  EXPECT_EQ(WEXITSTATUS(run(std::string(TIDEWATCH_CLI_PATH) + " eval /nonexistent/dir -q")), 3);
  EXPECT_EQ(WEXITSTATUS(run(std::string(TIDEWATCH_CLI_PATH) + " track " + (*dir_ / "seq").string() +
                            " -q --set tracking.association.alpha=3")), 5);
}

}  // namespace
}  // namespace tidewatch
