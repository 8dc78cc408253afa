#pragma once
// The camera frames of `tidewatch sim vehicle` (TCP, see frame_transport.hpp) as an io::FrameSource, so
// the monocular pipeline can read them like any other input: spec `tcp:HOST:PORT`.
#include <memory>
#include <string>

#include "tidewatch/io/frame_source.hpp"
#include "tidewatch/link/frame_transport.hpp"

namespace tidewatch::link {

/// True for a spec this source reads (`tcp:...`).
bool is_sim_vehicle_spec(const std::string& spec);

class SimVehicleFrameSource : public io::FrameSource {
 public:
  /// Connects to `spec` (tcp:HOST:PORT), waiting at most `connect_timeout_s` for the simulator.
  /// Throws io::InputError naming the spec when it is malformed or nobody serves frames there.
  explicit SimVehicleFrameSource(const std::string& spec, double connect_timeout_s = 10.0,
                                 double frame_timeout_s = 10.0);

  /// The next frame (grey frames are converted to BGR). False when the simulator ended the run (closed
  /// the connection) or sent nothing for frame_timeout_s; end_reason() says which.
  bool read(io::Frame& frame) override;
  std::string name() const override { return spec_; }
  const std::string& end_reason() const { return end_reason_; }

 private:
  std::string spec_;
  double frame_timeout_s_;
  std::unique_ptr<FrameClient> client_;
  std::string end_reason_;
};

}  // namespace tidewatch::link
