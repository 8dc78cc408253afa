#include "tidewatch/link/sim_vehicle_source.hpp"

#include <opencv2/imgproc.hpp>

namespace tidewatch::link {

bool is_sim_vehicle_spec(const std::string& spec) { return spec.compare(0, 4, "tcp:") == 0; }

SimVehicleFrameSource::SimVehicleFrameSource(const std::string& spec, double connect_timeout_s, double frame_timeout_s)
    : spec_(spec), frame_timeout_s_(frame_timeout_s) {
  try {
    client_ = std::make_unique<FrameClient>(parse_endpoint(spec, "tcp"), connect_timeout_s);
  } catch (const LinkError& e) {
    throw io::InputError(std::string(e.what()) + " (is `tidewatch sim vehicle` running?)");
  }
}

bool SimVehicleFrameSource::read(io::Frame& frame) {
  if (!end_reason_.empty()) return false;
  try {
    auto f = client_->receive(frame_timeout_s_);
    if (!f) {
      end_reason_ = "no frame from " + spec_ + " for " + std::to_string(frame_timeout_s_) + " s";
      return false;
    }
    frame.index = static_cast<int>(f->index);
    frame.time_s = f->time_s;
    frame.stem.clear();
    if (f->image.channels() == 1) {
      cv::cvtColor(f->image, frame.bgr, cv::COLOR_GRAY2BGR);
    } else {
      frame.bgr = f->image;
    }
    return true;
  } catch (const LinkError& e) {
    end_reason_ = e.what();
    return false;
  }
}

}  // namespace tidewatch::link
