// Config input: a YAML file (-c) or --set assignments, into the two largest config types. An even first
// byte makes the rest a YAML file, an odd one a list of key=value lines. What loads must dump to YAML that
// loads back to the same dump.
#include <cstdlib>
#include <sstream>

#include "fuzz_input.hpp"
#include "tidewatch/core/params.hpp"
#include "tidewatch/surface/config.hpp"
#include "tidewatch/underwater/config.hpp"

namespace {

template <class Config>
void run(bool yaml, const std::string& text) {
  Config config;
  tidewatch::ParamList list = tidewatch::describe(config);
  try {
    if (yaml) {
      list.load_yaml_text(text, "fuzz.yaml");
    } else {
      std::istringstream lines(text);
      std::string line;
      while (std::getline(lines, line)) list.set_assignment(line);
    }
  } catch (const tidewatch::ConfigError&) {
    return;
  }
  try {
    config.validate();  // cross-field checks may refuse a combination; that is an answer, not a failure
  } catch (const tidewatch::ConfigError&) {
  }
  const std::string dump = list.dump_yaml();
  Config again;
  tidewatch::ParamList back = tidewatch::describe(again);
  back.load_yaml_text(dump, "dump");  // throws (and so crashes the target) if the dump does not reload
  if (back.dump_yaml() != dump) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool yaml = (data[0] & 1) == 0;
  const std::string text = tidewatch::fuzz::as_string(data + 1, size - 1);
  run<tidewatch::underwater::UnderwaterConfig>(yaml, text);
  run<tidewatch::surface::SurfaceConfig>(yaml, text);
  return 0;
}
