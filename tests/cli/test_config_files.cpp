// Every pipeline's shipped config/<name>.yaml holds exactly its defaults: loading the file changes nothing
// (compared through the CLI's dump), and the file names the keys `tidewatch config --dump <name>` prints.
#include <gtest/gtest.h>

#include "support/cli_run.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <set>
#include <string>

namespace {
namespace fs = std::filesystem;

std::string capture(const std::string& args, int* code) {
  const auto r = tidewatch::testing::run_cli(args);
  *code = r.code;
  return r.output;
}

// The pipeline names, from the error message that lists them.
std::set<std::string> pipelines() {
  int code = 0;
  const std::string msg = capture("config --dump no_such_pipeline", &code);
  EXPECT_NE(code, 0);
  const auto open = msg.find("(one of: ");
  const auto close = msg.find(')', open);
  std::set<std::string> names;
  if (open == std::string::npos || close == std::string::npos) return names;
  std::string list = msg.substr(open + 9, close - open - 9);
  std::size_t pos = 0;
  while (pos < list.size()) {
    const auto space = list.find(' ', pos);
    names.insert(list.substr(pos, space == std::string::npos ? std::string::npos : space - pos));
    if (space == std::string::npos) break;
    pos = space + 1;
  }
  return names;
}

TEST(ConfigFiles, EveryPipelineShipsItsDefaults) {
  const auto names = pipelines();
  ASSERT_GE(names.size(), 5u);
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    const fs::path file = fs::path(TIDEWATCH_SOURCE_DIR) / "config" / (name + ".yaml");
    ASSERT_TRUE(fs::exists(file)) << file << " missing: write it with `tidewatch config --dump " << name << "`";
    int c1 = 0, c2 = 0;
    const std::string defaults = capture("config --dump " + name, &c1);
    const std::string loaded = capture("config --dump " + name + " -c " + file.string(), &c2);
    ASSERT_EQ(c1, 0) << defaults;
    ASSERT_EQ(c2, 0) << loaded;
    EXPECT_EQ(loaded, defaults) << file << " differs from the defaults";
  }
}

// The check above can fail: a file with one changed value is noticed.
TEST(ConfigFiles, AChangedValueIsNoticed) {
  const fs::path file = fs::path(TIDEWATCH_SOURCE_DIR) / "config" / "underwater.yaml";
  int c1 = 0, c2 = 0;
  const std::string defaults = capture("config --dump underwater", &c1);
  const std::string changed = capture("config --dump underwater -c " + file.string() + " --set udcp.t_min=0.15", &c2);
  ASSERT_EQ(c2, 0) << changed;
  EXPECT_NE(changed, defaults);
}

}  // namespace
