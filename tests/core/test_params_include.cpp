// `section: !include FILE` in a YAML config: the included file's mapping is read as that section, paths
// relative to the including file; a missing, cyclic or oversized include is an error naming the files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tidewatch/core/params.hpp"

namespace tidewatch {
namespace {
namespace fs = std::filesystem;

struct Sensor {
  int bits = 8;
  void describe(ParamList& l) { l.add("bits", &bits, 8, 16, "bit", "sample depth"); }
};
struct Camera {
  double focal_px = 500.0;
  int width_px = 640;
  Sensor sensor;
  void describe(ParamList& l) {
    l.add("focal_px", &focal_px, 1.0, 10000.0, "px", "focal length");
    l.add("width_px", &width_px, 16, 8192, "px", "image width");
    ScopedPrefix s(l, "sensor");
    sensor.describe(l);
  }
};
struct Rig {
  Camera left, right;
  bool rectify = false;
  void describe(ParamList& l) {
    {
      ScopedPrefix s(l, "left");
      left.describe(l);
    }
    {
      ScopedPrefix s(l, "right");
      right.describe(l);
    }
    l.add("rectify", &rectify, "rectify the pair");
  }
};

class ParamsInclude : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("params_include_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "parts");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  // The message of the ConfigError `load` throws, or "" when it throws none.
  static std::string error_of(ParamList& l, const std::string& path) {
    try {
      l.load_yaml_file(path);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(ParamsInclude, AnIncludedFileIsReadAsItsSectionRelativeToTheIncluder) {
  write("parts/left.yaml", "focal_px: 812.5\nwidth_px: 1280\n");
  write("parts/right.yaml", "width_px: 320\n");
  const std::string rig = write("rig.yaml", "left: !include parts/left.yaml\nright: !include parts/right.yaml\n"
                                            "rectify: true\n");
  Rig r;
  ParamList l = describe(r);
  l.load_yaml_file(rig);
  EXPECT_DOUBLE_EQ(r.left.focal_px, 812.5);
  EXPECT_EQ(r.left.width_px, 1280);
  EXPECT_DOUBLE_EQ(r.right.focal_px, 500.0);  // not in the included file: unchanged
  EXPECT_EQ(r.right.width_px, 320);
  EXPECT_TRUE(r.rectify);
}

TEST_F(ParamsInclude, IncludesNestAndResolveFromEachFilesOwnDirectory) {
  write("parts/sensor.yaml", "bits: 12\n");
  write("parts/left.yaml", "focal_px: 700\nsensor: !include sensor.yaml\n");  // next to left.yaml
  fs::create_directories(dir_ / "rigs");
  const std::string rig = write("rigs/rig.yaml", "left: !include ../parts/left.yaml\n");
  Rig r;
  ParamList l = describe(r);
  l.load_yaml_file(rig);
  EXPECT_DOUBLE_EQ(r.left.focal_px, 700.0);
  EXPECT_EQ(r.left.sensor.bits, 12);
  EXPECT_EQ(r.right.sensor.bits, 8);
  // Under another section the included keys are that section's: x.focal_px is no key of the rig.
  EXPECT_NE(error_of(l, write("outer.yaml", "x: !include parts/left.yaml\n")).find("x.focal_px"), std::string::npos);
}

TEST_F(ParamsInclude, AMissingIncludeNamesTheIncluderTheLineAndThePath) {
  const std::string rig = write("rig.yaml", "rectify: true\nleft: !include parts/nowhere.yaml\n");
  Rig r;
  ParamList l = describe(r);
  const std::string m = error_of(l, rig);
  ASSERT_FALSE(m.empty()) << "a missing include was accepted";
  EXPECT_NE(m.find(rig), std::string::npos) << m;
  EXPECT_NE(m.find("line 2"), std::string::npos) << m;
  EXPECT_NE(m.find((dir_ / "parts" / "nowhere.yaml").string()), std::string::npos) << m;
  EXPECT_NE(m.find("does not exist"), std::string::npos) << m;
  EXPECT_FALSE(r.rectify) << "nothing is set from a file that fails";
}

TEST_F(ParamsInclude, ACyclicIncludeIsAnErrorNotARecursion) {
  write("a.yaml", "left: !include b.yaml\n");
  write("b.yaml", "focal_px: !include a.yaml\n");
  const std::string self = write("self.yaml", "left: !include self.yaml\n");
  Rig r;
  ParamList l = describe(r);
  for (const std::string& path : {(dir_ / "a.yaml").string(), self}) {
    const std::string m = error_of(l, path);
    EXPECT_NE(m.find("cyclic include"), std::string::npos) << path << ": " << m;
  }
  EXPECT_NE(error_of(l, (dir_ / "a.yaml").string()).find((dir_ / "b.yaml").string()), std::string::npos)
      << "the file that includes again is named";
}

TEST_F(ParamsInclude, AnIncludeThatIsNotAMappingOfKnownKeysIsAnError) {
  write("parts/list.yaml", "- 1\n- 2\n");
  write("parts/typo.yaml", "focal_pxx: 3\n");
  write("parts/bad.yaml", "focal_px: [1, 2\n");
  Rig r;
  ParamList l = describe(r);
  EXPECT_NE(error_of(l, write("r1.yaml", "left: !include parts/list.yaml\n")).find("expected a mapping"),
            std::string::npos);
  EXPECT_NE(error_of(l, write("r2.yaml", "left: !include parts/typo.yaml\n")).find("left.focal_pxx"),
            std::string::npos);
  const std::string bad = error_of(l, write("r3.yaml", "left: !include parts/bad.yaml\n"));
  EXPECT_NE(bad.find("not valid YAML"), std::string::npos) << bad;
  EXPECT_NE(bad.find("bad.yaml"), std::string::npos) << bad;
  EXPECT_NE(error_of(l, write("r4.yaml", "left: !include\n")).find("expects a file name"), std::string::npos);
  EXPECT_NE(error_of(l, write("r5.yaml", "left: !include parts\n")).find("not a regular file"), std::string::npos);
}

TEST_F(ParamsInclude, AKeyFromAnIncludeGivenAgainIsGivenTwice) {
  write("parts/left.yaml", "focal_px: 812.5\n");
  Rig r;
  ParamList l = describe(r);
  const std::string m = error_of(l, write("rig.yaml", "left: !include parts/left.yaml\nleft.focal_px: 900\n"));
  EXPECT_NE(m.find("left.focal_px"), std::string::npos) << m;
  EXPECT_NE(m.find("twice"), std::string::npos) << m;
  EXPECT_DOUBLE_EQ(r.left.focal_px, 500.0);
}

TEST_F(ParamsInclude, AnOversizedIncludeIsRefusedBeforeItIsRead) {
  {
    std::ofstream big(dir_ / "parts" / "big.yaml");
    const std::string line = "# " + std::string(1022, 'x') + "\n";
    for (int i = 0; i < 1100; ++i) big << line;
  }
  Rig r;
  ParamList l = describe(r);
  EXPECT_NE(error_of(l, write("rig.yaml", "left: !include parts/big.yaml\n")).find("larger than 1 MiB"),
            std::string::npos);
}

}  // namespace
}  // namespace tidewatch
