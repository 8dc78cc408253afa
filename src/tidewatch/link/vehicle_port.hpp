#pragma once
// The vehicle's end of the MAVLink link: one UDP socket any sender may reach, as an ArduSub vehicle (or
// its SITL) listens for ground stations and companion computers.
//
// - Each sender (IPv4 address and port) gets its own stream parser (SenderParsers), so one sender's
//   garbage never delays another's frames.
// - Replies (the vehicle's HEARTBEAT) go only to senders that have spoken valid MAVLink: a sender of
//   garbage, or of a datagram that happens to reach the port, hears nothing.
// - Receiving is bounded by the caller: one datagram per receive() call, with the wait the caller
//   chooses; the port owns no thread and no clock.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "tidewatch/core/params.hpp"
#include "tidewatch/link/mavlink.hpp"
#include "tidewatch/link/sender_parsers.hpp"
#include "tidewatch/link/udp.hpp"

namespace tidewatch::link {

struct VehiclePortOptions {
  int max_senders = 16;  ///< parsers kept at once; see SenderParsers for the eviction order

  void describe(ParamList& list);
  /// Throws ConfigError naming the field.
  void validate() const;
};

struct VehiclePortStats {
  std::uint64_t replies_sent = 0;    ///< datagrams sent to verified senders
  std::uint64_t reply_failures = 0;  ///< would block or failed (counted by the socket as well)
};

class VehiclePort {
 public:
  /// Binds `local`; `system_id` / `component_id` are the vehicle's own MAVLink ids.
  /// Throws LinkError if the socket cannot be bound, ConfigError for bad options.
  VehiclePort(const SocketAddress& local, std::uint8_t system_id, std::uint8_t component_id,
              const VehiclePortOptions& options = {});

  /// Waits at most `timeout_s` (0 = only what is queued) for one datagram and returns the valid frames
  /// in it (an empty vector for garbage); nullopt when no datagram arrived.
  std::optional<std::vector<Frame>> receive(double timeout_s);

  /// Sends `message` to every sender that has spoken valid MAVLink; returns how many it went to.
  template <class Message>
  std::size_t send_to_verified(const Message& message) {
    const std::vector<SocketAddress> to = parsers_.verified_senders();
    if (to.empty()) return 0;
    return send_datagram(encoder_.encode(message), to);
  }

  SocketAddress local_address() const { return socket_.local_address(); }
  const SenderParsers& parsers() const { return parsers_; }
  const UdpSocket& socket() const { return socket_; }
  const VehiclePortStats& stats() const { return stats_; }

 private:
  std::size_t send_datagram(const std::vector<std::uint8_t>& datagram, const std::vector<SocketAddress>& to);

  UdpSocket socket_;
  SenderParsers parsers_;
  FrameEncoder encoder_;
  VehiclePortStats stats_;
};

}  // namespace tidewatch::link
