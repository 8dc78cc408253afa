#include "tidewatch/sim/synthetic_source.hpp"

#include <algorithm>
#include <cctype>

namespace tidewatch::sim {

SyntheticFrameSource::SyntheticFrameSource(const UnderwaterSimConfig& config) : config_(config), stream_(config) {}

bool SyntheticFrameSource::read(io::Frame& frame) {
  if (!stream_.next(last_)) return false;
  frame.index = last_.index;
  frame.time_s = last_.time_s;
  frame.bgr = last_.bgr;
  frame.stem.clear();
  return true;
}

bool parse_synthetic_spec(const std::string& spec, int& seed) {
  if (spec == "synthetic") return true;
  if (spec.rfind("synthetic:", 0) != 0) return false;
  const std::string s = spec.substr(10);
  if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); })) {
    throw io::InputError(spec + ": expected synthetic or synthetic:SEED with SEED a non-negative integer");
  }
  seed = std::stoi(s);
  return true;
}

}  // namespace tidewatch::sim
