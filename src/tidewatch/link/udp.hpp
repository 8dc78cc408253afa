#pragma once
// Non-blocking IPv4 UDP for the vehicle link (POSIX sockets).
//
// Endpoints are written `udp:HOST:PORT` (HOST an IPv4 address or a name that resolves to one).
// A send never blocks: when the socket buffer is full the datagram is dropped and counted.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace tidewatch::link {

/// The largest UDP payload over IPv4.
inline constexpr std::size_t kMaxDatagramBytes = 65507;

/// A link problem (bad endpoint text, socket failure); the message names the endpoint and the cause.
class LinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// `SCHEME:HOST:PORT` as written by the user (scheme "udp" for the vehicle link, "tcp" for frames).
struct UdpEndpoint {
  std::string host;
  std::uint16_t port = 0;
  std::string scheme = "udp";

  /// Parses `udp:HOST:PORT`; throws LinkError naming the text and what was expected.
  /// Port 0 (any free port) is accepted only when `allow_port_zero` (for a socket to bind).
  static UdpEndpoint parse(const std::string& text, bool allow_port_zero = false);
  std::string to_string() const { return scheme + ":" + host + ":" + std::to_string(port); }
};

/// Parses `SCHEME:HOST:PORT` with the given scheme ("udp", "tcp"), same rules as UdpEndpoint::parse.
UdpEndpoint parse_endpoint(const std::string& text, const std::string& scheme, bool allow_port_zero = false);

/// A resolved IPv4 address and port, in host byte order.
struct SocketAddress {
  std::uint32_t ipv4 = 0;  ///< 0 = any (INADDR_ANY) when binding
  std::uint16_t port = 0;
  std::string to_string() const;  ///< "127.0.0.1:14550"
  bool operator==(const SocketAddress& o) const { return ipv4 == o.ipv4 && port == o.port; }
  bool operator!=(const SocketAddress& o) const { return !(*this == o); }
};

/// Resolves the host of `endpoint` to an IPv4 address; throws LinkError if it cannot.
SocketAddress resolve(const UdpEndpoint& endpoint);

enum class SendStatus {
  kSent,
  kWouldBlock,  ///< socket buffer full: dropped (counted), the caller is not delayed
  kError,       ///< e.g. ECONNREFUSED from an earlier datagram, network unreachable: counted
};

struct UdpStats {
  std::uint64_t datagrams_sent = 0;
  std::uint64_t bytes_sent = 0;
  std::uint64_t dropped_would_block = 0;
  std::uint64_t send_errors = 0;
  std::uint64_t datagrams_received = 0;
  std::uint64_t receive_errors = 0;
  int last_errno = 0;  ///< errno of the last failed send or receive
};

struct Datagram {
  std::vector<std::uint8_t> bytes;
  SocketAddress from;
};

/// A non-blocking UDP socket. Move-only; closes its descriptor on destruction.
class UdpSocket {
 public:
  /// Opens a socket bound to `local` (ipv4 0 = all interfaces, port 0 = an ephemeral port).
  /// Throws LinkError if the socket cannot be created or bound.
  explicit UdpSocket(const SocketAddress& local = {});
  ~UdpSocket();
  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  /// Sends one datagram without blocking.
  SendStatus send_to(const std::uint8_t* data, std::size_t n, const SocketAddress& to);
  SendStatus send_to(const std::vector<std::uint8_t>& data, const SocketAddress& to) {
    return send_to(data.data(), data.size(), to);
  }
  /// Waits at most `timeout_s` (0 = only what is already queued) for one datagram.
  std::optional<Datagram> receive(double timeout_s);
  /// The bound address (the ephemeral port is filled in).
  SocketAddress local_address() const;
  const UdpStats& stats() const { return stats_; }

 private:
  int fd_ = -1;
  UdpStats stats_;
  std::vector<std::uint8_t> buffer_;  ///< receive buffer, kMaxDatagramBytes once used
};

}  // namespace tidewatch::link
