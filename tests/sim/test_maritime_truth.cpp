// Ground-truth JSON of the synthetic maritime stream.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tidewatch/sim/maritime_truth.hpp"

namespace tidewatch::sim {
namespace {
namespace fs = std::filesystem;

MaritimeFrameTruth sample() {
  MaritimeFrameTruth t;
  t.index = 17;
  t.time_s = 1.7;
  t.roll_rad = 0.02;
  t.pitch_rad = -0.01;
  t.yaw_rad = 0.3;
  t.camera_height_m = 0.7;
  t.water_normal = Eigen::Vector3d(0.01, -0.9998, 0.02);
  t.water_offset_m = 0.7;
  MaritimeObstacleTruth o;
  o.id = 3;
  o.kind = "boat";
  o.centre_m = {1.5, -0.2, 12.25};
  o.size_m = {2.0, 0.9, 4.5};
  o.box_px = {100.25, 200.5, 40.0, 18.75};
  o.distance_m = o.centre_m.norm();
  o.nearest_m = 10.1;
  o.moving = true;
  o.truncated = false;
  o.visible_fraction = 0.75;  // rendered: partly hidden, with its visible box
  o.silhouette_px = 700;
  o.visible_box_px = {101, 201, 30, 18};
  t.obstacles.push_back(o);
  o.id = 4;
  o.kind = "pier";
  o.moving = false;
  o.truncated = true;
  o.visible_fraction = -1.0;  // truth() only: none of the three
  o.silhouette_px = -1;
  o.visible_box_px = {};
  t.obstacles.push_back(o);
  t.distractor_boxes = {{5, 6, 7, 8}, {50, 60, 10, 5}};
  t.distractor_kinds = {"reflection", "glint"};
  t.sea_edge = {{0, 240}, {319.5, 238}, {639, 236.5}};
  return t;
}

TEST(MaritimeTruth, JsonRoundTrip) {
  const fs::path dir = fs::temp_directory_path() / ("tidewatch_test_truth_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const MaritimeFrameTruth a = sample();
  write_maritime_truth((dir / "t.json").string(), a);
  const MaritimeFrameTruth b = read_maritime_truth((dir / "t.json").string());
  EXPECT_EQ(b.index, a.index);
  EXPECT_DOUBLE_EQ(b.time_s, a.time_s);
  EXPECT_DOUBLE_EQ(b.roll_rad, a.roll_rad);
  EXPECT_DOUBLE_EQ(b.pitch_rad, a.pitch_rad);
  EXPECT_DOUBLE_EQ(b.yaw_rad, a.yaw_rad);
  EXPECT_DOUBLE_EQ(b.camera_height_m, a.camera_height_m);
  EXPECT_EQ(b.water_normal, a.water_normal);
  EXPECT_DOUBLE_EQ(b.water_offset_m, a.water_offset_m);
  ASSERT_EQ(b.obstacles.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto &x = a.obstacles[i], &y = b.obstacles[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.centre_m, y.centre_m);
    EXPECT_EQ(x.size_m, y.size_m);
    EXPECT_EQ(x.box_px, y.box_px);
    EXPECT_DOUBLE_EQ(x.distance_m, y.distance_m);
    EXPECT_DOUBLE_EQ(x.nearest_m, y.nearest_m);
    EXPECT_EQ(x.moving, y.moving);
    EXPECT_EQ(x.truncated, y.truncated);
    EXPECT_DOUBLE_EQ(x.visible_fraction, y.visible_fraction);
    EXPECT_EQ(x.silhouette_px, y.silhouette_px);
    EXPECT_EQ(x.visible_box_px, y.visible_box_px);
  }
  EXPECT_FALSE(b.obstacles[0].visible_box_px.empty());
  EXPECT_EQ(b.distractor_boxes, a.distractor_boxes);
  EXPECT_EQ(b.distractor_kinds, a.distractor_kinds);
  EXPECT_EQ(b.sea_edge, a.sea_edge);
  fs::remove_all(dir);
}

void expect_truth_error(const nlohmann::json& j, const std::string& word) {
  try {
    truth_from_json(j, "gt/00000017.json");
    FAIL() << "no error for " << j.dump();
  } catch (const TruthError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("gt/00000017.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find(word), std::string::npos) << "'" << word << "' not in: " << msg;
  }
}

TEST(MaritimeTruth, MalformedFieldsAreNamed) {
  const nlohmann::json good = truth_to_json(sample());
  ASSERT_NO_THROW(truth_from_json(good, "x"));
  for (const char* field : {"index", "time_s", "roll_rad", "obstacles", "distractors", "sea_edge", "water_plane"}) {
    nlohmann::json j = good;
    j.erase(field);
    expect_truth_error(j, std::string("'") + field + "' is missing");
  }
  nlohmann::json j = good;
  j["obstacles"][1].erase("box_px");
  expect_truth_error(j, "obstacles[1]: field 'box_px' is missing");
  j = good;
  j["obstacles"][0]["box_px"] = {1, 2, 3};
  expect_truth_error(j, "obstacles[0].box_px");
  j = good;
  j["obstacles"][0]["box_px"] = {1, 2, -3, 4};
  expect_truth_error(j, "negative");
  j = good;
  j["obstacles"][0]["centre_m"] = {1, "a", 3};
  expect_truth_error(j, "obstacles[0].centre_m");
  j = good;
  j["obstacles"][0]["moving"] = 1;
  expect_truth_error(j, "obstacles[0].moving");
  j = good;
  j["index"] = 1.5;
  expect_truth_error(j, "frame.index");
  j = good;
  j["sea_edge"][2] = {1};
  expect_truth_error(j, "sea_edge[2]");
  expect_truth_error(nlohmann::json::array({1, 2}), "expected a JSON object");
}

TEST(MaritimeTruth, InvalidAndTruncatedFiles) {
  const fs::path dir = fs::temp_directory_path() / ("tidewatch_test_truth_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  EXPECT_THROW(read_maritime_truth((dir / "missing.json").string()), TruthError);
  const std::string full = truth_to_json(sample()).dump();
  std::ofstream((dir / "cut.json").string()) << full.substr(0, full.size() / 2);
  try {
    read_maritime_truth((dir / "cut.json").string());
    FAIL();
  } catch (const TruthError& e) {
    EXPECT_NE(std::string(e.what()).find("invalid JSON"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cut.json"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tidewatch::sim
