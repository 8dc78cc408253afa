// The parameter files are generated from the config structs' describe(), the one description of every
// parameter: config/NAME.yaml is exactly `tidewatch config --dump NAME` and docs/config/NAME.md exactly
// `tidewatch config --markdown NAME` (`make config-files` writes both). config/track.yaml is composed:
// it includes the files of its parts (`surface: !include surface.yaml`, ...), `config --dump track
// --composed`, and loads to the track config's defaults.
#include <gtest/gtest.h>

#include "support/cli_run.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;
using tidewatch::testing::run_cli;

std::vector<std::string> pipelines() {
  const auto r = run_cli("config --list");
  EXPECT_EQ(r.code, 0) << r.output;
  std::vector<std::string> names;
  std::istringstream in(r.output);
  std::string name;
  while (std::getline(in, name)) {
    if (!name.empty()) names.push_back(name);
  }
  return names;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ConfigFiles, EveryCommittedParameterFileIsWhatIsGenerated) {
  const auto names = pipelines();
  ASSERT_GE(names.size(), 8u);
  const fs::path root(TIDEWATCH_SOURCE_DIR);
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    const auto md = run_cli("config --markdown " + name);
    ASSERT_EQ(md.code, 0) << md.output;
    EXPECT_EQ(read_file(root / "docs" / "config" / (name + ".md")), md.output)
        << "docs/config/" << name << ".md is not what `tidewatch config --markdown " << name
        << "` prints: run `make config-files`";
    const auto yaml = run_cli("config --dump " + name + " --composed");
    ASSERT_EQ(yaml.code, 0) << yaml.output;
    EXPECT_EQ(read_file(root / "config" / (name + ".yaml")), yaml.output)
        << "config/" << name << ".yaml is not what `tidewatch config --dump " << name
        << " --composed` prints: run `make config-files`";
  }
}

TEST(ConfigFiles, EveryShippedFileLoadsToItsDefaults) {
  for (const auto& name : pipelines()) {
    SCOPED_TRACE(name);
    const fs::path file = fs::path(TIDEWATCH_SOURCE_DIR) / "config" / (name + ".yaml");
    const auto defaults = run_cli("config --dump " + name);
    const auto loaded = run_cli("config --dump " + name + " -c " + file.string());
    ASSERT_EQ(loaded.code, 0) << loaded.output;
    EXPECT_EQ(loaded.output, defaults.output) << file << " does not load to the defaults";
  }
}

// config/track.yaml repeats no key: it includes its parts' files, and a value changed in one of them is
// what the track config reads.
TEST(ConfigFiles, TrackYamlIncludesItsPartsFiles) {
  const fs::path config = fs::path(TIDEWATCH_SOURCE_DIR) / "config";
  const std::string track = read_file(config / "track.yaml");
  for (const char* line : {"\nsurface: !include surface.yaml\n", "\ntracking: !include tracking.yaml\n",
                           "\neval: !include eval.yaml\n"}) {
    EXPECT_NE(track.find(line), std::string::npos) << line << "\n" << track;
  }
  const fs::path dir = fs::path(::testing::TempDir()) / "config_files_track";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* name : {"track.yaml", "surface.yaml", "tracking.yaml", "eval.yaml"}) {
    fs::copy_file(config / name, dir / name);
  }
  std::string tracking = read_file(dir / "tracking.yaml");
  const std::string from = "  alpha: 0.5  #", to = "  alpha: 0.25  #";
  ASSERT_NE(tracking.find(from), std::string::npos) << tracking;
  tracking.replace(tracking.find(from), from.size(), to);
  std::ofstream(dir / "tracking.yaml") << tracking;
  const auto loaded = run_cli("config --dump track -c " + (dir / "track.yaml").string());
  ASSERT_EQ(loaded.code, 0) << loaded.output;
  EXPECT_NE(loaded.output.find(" alpha: 0.25  #"), std::string::npos) << loaded.output;
  fs::remove(dir / "eval.yaml");
  const auto missing = run_cli("config --dump track -c " + (dir / "track.yaml").string());
  EXPECT_EQ(missing.code, 5) << missing.output;
  EXPECT_NE(missing.output.find((dir / "eval.yaml").string()), std::string::npos) << missing.output;
  fs::remove_all(dir);
}

// The comparison above can fail: a file with one changed value is noticed.
TEST(ConfigFiles, AChangedValueIsNoticed) {
  const fs::path file = fs::path(TIDEWATCH_SOURCE_DIR) / "config" / "underwater.yaml";
  const auto defaults = run_cli("config --dump underwater");
  const auto changed = run_cli("config --dump underwater -c " + file.string() + " --set udcp.t_min=0.15");
  ASSERT_EQ(changed.code, 0) << changed.output;
  EXPECT_NE(changed.output, defaults.output);
}

}  // namespace
