// The module boundaries: every `#include "tidewatch/<module>/..."` in src/tidewatch/<name>/ names <name>
// itself or a module that <name> declares in CMakeLists.txt (tidewatch_module(... DEPS ...)), the
// declared graph has no cycle, and every folder of src/tidewatch is a declared module.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using ModuleDeps = std::map<std::string, std::set<std::string>>;

/// Reads the "name: dep;dep" lines CMake writes for every module.
ModuleDeps read_module_deps(const std::string& path) {
  ModuleDeps deps;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::set<std::string>& d = deps[line.substr(0, colon)];
    std::stringstream rest(line.substr(colon + 1));
    std::string dep;
    while (std::getline(rest, dep, ';')) {
      dep.erase(0, dep.find_first_not_of(' '));
      if (!dep.empty()) d.insert(dep);
    }
  }
  return deps;
}

/// "file: includes <module>, not declared by <name>" for each undeclared include under `src_root`.
std::vector<std::string> undeclared_includes(const fs::path& src_root, const ModuleDeps& deps) {
  static const std::regex include_re(R"re(^\s*#\s*include\s*"tidewatch/([a-z_]+)/)re");
  std::vector<std::string> problems;
  for (const auto& [name, declared] : deps) {
    const fs::path dir = src_root / name;
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      std::ifstream in(entry.path());
      std::string line;
      std::smatch m;
      while (std::getline(in, line)) {
        if (!std::regex_search(line, m, include_re)) continue;
        const std::string target = m[1];
        if (target != name && declared.count(target) == 0) {
          problems.push_back(entry.path().filename().string() + ": includes " + target + ", not declared by " + name);
        }
      }
    }
  }
  return problems;
}

/// A module on a cycle of the declared graph, or "" when there is none.
std::string module_on_cycle(const ModuleDeps& deps) {
  std::map<std::string, int> state;  // 0 new, 1 on the stack, 2 done
  std::function<bool(const std::string&)> visit = [&](const std::string& m) {
    if (state[m] == 1) return true;
    if (state[m] == 2) return false;
    state[m] = 1;
    const auto it = deps.find(m);
    if (it != deps.end()) {
      for (const std::string& d : it->second) {
        if (visit(d)) return true;
      }
    }
    state[m] = 2;
    return false;
  };
  for (const auto& entry : deps) {
    if (visit(entry.first)) return entry.first;
  }
  return "";
}

TEST(ModuleLayering, CheckerFindsAnUndeclaredIncludeAndACycle) {
  const fs::path root = fs::temp_directory_path() / "tidewatch_layering_check";
  fs::remove_all(root);
  fs::create_directories(root / "io");
  std::ofstream(root / "io" / "reader.hpp") << "#include \"tidewatch/core/params.hpp\"\n"
                                               "  #include \"tidewatch/surface/point_cloud.hpp\"\n"
                                               "#include \"tidewatch/io/other.hpp\"\n";
  const ModuleDeps deps = {{"core", {}}, {"io", {"core"}}, {"surface", {"core"}}};
  const std::vector<std::string> problems = undeclared_includes(root, deps);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0], "reader.hpp: includes surface, not declared by io");
  EXPECT_EQ(module_on_cycle(deps), "");
  EXPECT_NE(module_on_cycle({{"a", {"b"}}, {"b", {"c"}}, {"c", {"a"}}}), "");
  fs::remove_all(root);
}

TEST(ModuleLayering, EveryIncludeIsDeclaredAndTheGraphHasNoCycle) {
  const ModuleDeps deps = read_module_deps(TIDEWATCH_MODULE_DEPS_FILE);
  ASSERT_GE(deps.size(), 10u) << "no module list in " << TIDEWATCH_MODULE_DEPS_FILE;
  const fs::path src = fs::path(TIDEWATCH_SOURCE_DIR) / "src" / "tidewatch";
  for (const auto& entry : fs::directory_iterator(src)) {
    if (entry.is_directory()) {
      EXPECT_EQ(deps.count(entry.path().filename().string()), 1u)
          << entry.path() << " is not a module declared in CMakeLists.txt";
    }
  }
  for (const std::string& problem : undeclared_includes(src, deps)) ADD_FAILURE() << problem;
  EXPECT_EQ(module_on_cycle(deps), "") << "the declared module graph has a cycle";
}

}  // namespace
