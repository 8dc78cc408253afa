#pragma once
// The synthetic underwater stream as a frame source (`tidewatch avoid synthetic[:seed]`), with the
// ground truth of the last frame read.
#include <string>

#include "tidewatch/io/frame_source.hpp"
#include "tidewatch/sim/underwater_stream.hpp"

namespace tidewatch::sim {

class SyntheticFrameSource : public io::FrameSource {
 public:
  explicit SyntheticFrameSource(const UnderwaterSimConfig& config);
  bool read(io::Frame& frame) override;
  long size_hint() const override { return config_.frames > 0 ? config_.frames : -1; }
  std::string name() const override { return "synthetic:" + std::to_string(config_.seed); }
  /// Ground truth (range, free mask, pose) of the frame last returned by read().
  const UnderwaterFrame& truth() const { return last_; }

 private:
  UnderwaterSimConfig config_;
  SyntheticUnderwaterStream stream_;
  UnderwaterFrame last_;
};

/// Parses "synthetic" or "synthetic:SEED"; returns false if `spec` is not of that form.
/// Throws io::InputError for "synthetic:" followed by something that is not a non-negative integer.
bool parse_synthetic_spec(const std::string& spec, int& seed);

}  // namespace tidewatch::sim
