// `tidewatch sim underwater` end to end, and the sim_underwater config.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "tidewatch/sim/underwater_stream.hpp"

namespace tidewatch::sim {
namespace {

namespace fs = std::filesystem;

int run(const std::string& args) {
  const std::string cmd = std::string(TIDEWATCH_CLI_PATH) + " " + args + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("tidewatch_test_sim_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

TEST(SimUnderwaterCli, WritesImagesRangesMasksPosesAndWorld) {
  const fs::path dir = temp_dir("cli");
  const std::string size = " --set width_px=64 --set height_px=36";
  ASSERT_EQ(run("sim underwater -o " + dir.string() + " --frames 3 --seed 2 --first 10" + size), 0);
  UnderwaterSimConfig c;
  c.width_px = 64;
  c.height_px = 36;
  c.seed = 2;
  SyntheticUnderwaterStream stream(c);
  for (int i = 10; i < 13; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06d", i);
    const cv::Mat image = cv::imread((dir / "images" / (std::string(name) + ".png")).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat range = cv::imread((dir / "range" / (std::string(name) + ".tiff")).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat mask = cv::imread((dir / "masks" / (std::string(name) + ".png")).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(image.empty()) << name;
    ASSERT_EQ(range.type(), CV_32F) << name;
    ASSERT_EQ(mask.type(), CV_8U) << name;
    const UnderwaterFrame f = stream.frame(i);
    EXPECT_EQ(cv::norm(image, f.bgr, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(mask, f.free_mask, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::countNonZero(range != f.range_m), 0);  // exact, +inf included
  }
  std::ifstream jsonl(dir / "frames.jsonl");
  std::string line;
  int lines = 0;
  while (std::getline(jsonl, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j.at("index").get<int>(), 10 + lines);
    EXPECT_EQ(j.at("position_m").size(), 3u);
    EXPECT_TRUE(j.contains("yaw_rad") && j.contains("time_s"));
    ++lines;
  }
  EXPECT_EQ(lines, 3);
  std::ifstream world_file(dir / "world.json");
  const auto world = nlohmann::json::parse(world_file);
  EXPECT_GT(world.at("primitives").size(), 20u);
  EXPECT_EQ(world.at("primitives")[0].count("kind"), 1u);

  // A second run into the non-empty directory needs --overwrite (exit code 4 otherwise).
  EXPECT_EQ(run("sim underwater -o " + dir.string() + " --frames 1" + size), 4);
  EXPECT_EQ(run("sim underwater -o " + dir.string() + " --frames 1 --overwrite" + size), 0);
  fs::remove_all(dir);
}

TEST(SimUnderwaterCli, BadConfigIsExitCode5) {
  const fs::path dir = temp_dir("badcfg");
  EXPECT_EQ(run("sim underwater -o " + dir.string() + " --frames 1 --set eta_bgr_per_m=[0.1,0.2]"), 5);
  EXPECT_EQ(run("sim underwater -o " + dir.string() + " --frames 1 --set no_such_key=1"), 5);
  EXPECT_EQ(run("sim underwater -o " + dir.string() + " --frames 1 --set altitude_m=9"), 5);
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_EQ(run("config --dump sim_underwater"), 0);
}

TEST(SimUnderwaterConfig, DescribeCoversTheKeysAndValidates) {
  UnderwaterSimConfig c;
  ParamList list = describe(c);
  for (const char* key : {"seed", "width_px", "height_px", "hfov_deg", "eta_bgr_per_m", "global_light_bgr",
                          "flicker_amplitude", "flicker_period_s", "particles", "particle_density_per_m3",
                          "noise_sigma_dn", "speed_mps", "frame_rate_hz", "free_distance_m"}) {
    EXPECT_NE(list.find(key), nullptr) << key;
  }
  list.set_assignment("eta_bgr_per_m=[0.3, 0.25, 0.9]");
  EXPECT_DOUBLE_EQ(c.eta_bgr_per_m[2], 0.9);
  EXPECT_THROW(list.set_assignment("hfov_deg=200"), ConfigError);
  c.altitude_m = 7.0;
  try {
    c.validate();
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("altitude_m"), std::string::npos);
  }
  c = UnderwaterSimConfig{};
  c.eta_bgr_per_m = {0.1, 0.2};
  EXPECT_THROW(c.validate(), ConfigError);
  EXPECT_THROW(UnderwaterRenderer{c}, ConfigError);
}

TEST(SimUnderwaterConfig, ShippedYamlHoldsTheDefaults) {
  const std::string path = std::string(TIDEWATCH_SOURCE_DIR) + "/config/sim_underwater.yaml";
  UnderwaterSimConfig defaults, loaded;
  loaded.seed = 12345;  // must be overwritten by the file
  ParamList from_file = describe(loaded);
  from_file.load_yaml_file(path);
  EXPECT_EQ(from_file.dump_yaml(), describe(defaults).dump_yaml());
}

}  // namespace
}  // namespace tidewatch::sim
