#include "tidewatch/link/vehicle_port.hpp"

#include <string>

namespace tidewatch::link {

void VehiclePortOptions::describe(ParamList& list) {
  list.add("max_senders", &max_senders, 1, 1024, "1",
           "MAVLink senders with their own parser at once; the least recently heard unverified one is evicted first");
}

void VehiclePortOptions::validate() const {
  if (max_senders < 1 || max_senders > 1024) {
    throw ConfigError("max_senders = " + std::to_string(max_senders) + ": expected 1..1024");
  }
}

namespace {

std::size_t checked_max_senders(const VehiclePortOptions& options) {
  options.validate();
  return static_cast<std::size_t>(options.max_senders);
}

}  // namespace

VehiclePort::VehiclePort(const SocketAddress& local, std::uint8_t system_id, std::uint8_t component_id,
                         const VehiclePortOptions& options)
    : socket_(local), parsers_(checked_max_senders(options)), encoder_(system_id, component_id) {}

std::optional<std::vector<Frame>> VehiclePort::receive(double timeout_s) {
  auto d = socket_.receive(timeout_s);
  if (!d) return std::nullopt;
  return parsers_.push(d->from, d->bytes);
}

std::size_t VehiclePort::send_datagram(const std::vector<std::uint8_t>& datagram, const std::vector<SocketAddress>& to) {
  std::size_t sent = 0;
  for (const SocketAddress& a : to) {
    if (socket_.send_to(datagram, a) == SendStatus::kSent) {
      ++sent;
      ++stats_.replies_sent;
    } else {
      ++stats_.reply_failures;
    }
  }
  return sent;
}

}  // namespace tidewatch::link
