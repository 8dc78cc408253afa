// The maritime ground-truth JSON (DIR/ground_truth/%08d.json) on arbitrary text; what parses must survive
// a write-read round trip unchanged.
#include <cstdlib>

#include "fuzz_input.hpp"
#include "tidewatch/sim/maritime_truth.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace sim = tidewatch::sim;
  try {
    const sim::MaritimeFrameTruth t = sim::parse_maritime_truth(tidewatch::fuzz::as_string(data, size), "fuzz.json");
    const std::string again = sim::truth_to_json(t).dump();
    if (sim::truth_to_json(sim::parse_maritime_truth(again, "round trip")).dump() != again) std::abort();
  } catch (const sim::TruthError&) {
  }
  return 0;
}
