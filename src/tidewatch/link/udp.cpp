#include "tidewatch/link/udp.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>

namespace tidewatch::link {

namespace {

sockaddr_in to_sockaddr(const SocketAddress& a) {
  sockaddr_in s{};
  s.sin_family = AF_INET;
  s.sin_addr.s_addr = htonl(a.ipv4);
  s.sin_port = htons(a.port);
  return s;
}

SocketAddress from_sockaddr(const sockaddr_in& s) {
  return SocketAddress{ntohl(s.sin_addr.s_addr), ntohs(s.sin_port)};
}

std::string errno_text(int e) { return std::string(std::strerror(e)); }

}  // namespace

UdpEndpoint UdpEndpoint::parse(const std::string& text, bool allow_port_zero) {
  return parse_endpoint(text, "udp", allow_port_zero);
}

UdpEndpoint parse_endpoint(const std::string& text, const std::string& scheme, bool allow_port_zero) {
  const std::string prefix = scheme + ":";
  const std::string expected = "expected " + scheme + ":HOST:PORT, e.g. " + scheme + ":127.0.0.1:14550";
  if (text.compare(0, prefix.size(), prefix) != 0) {
    std::string upper = scheme;
    for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    throw LinkError("endpoint '" + text + "': " + expected + " (only " + upper + " is supported here)");
  }
  const std::string rest = text.substr(prefix.size());
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos) {
    throw LinkError("endpoint '" + text + "': no port; " + expected);
  }
  UdpEndpoint e;
  e.scheme = scheme;
  e.host = rest.substr(0, colon);
  const std::string port_text = rest.substr(colon + 1);
  if (e.host.empty()) throw LinkError("endpoint '" + text + "': empty host; " + expected);
  if (e.host.find(':') != std::string::npos) {
    throw LinkError("endpoint '" + text + "': host '" + e.host + "' is not an IPv4 address or name (IPv6 is not supported)");
  }
  if (port_text.empty() || port_text.size() > 5 || port_text.find_first_not_of("0123456789") != std::string::npos) {
    throw LinkError("endpoint '" + text + "': port '" + port_text + "' is not a number in 1..65535");
  }
  const long port = std::stol(port_text);
  if (port > 65535 || (port == 0 && !allow_port_zero)) {
    throw LinkError("endpoint '" + text + "': port " + port_text + " is outside 1..65535" +
                    (allow_port_zero ? "" : " (0 is only allowed when listening)"));
  }
  e.port = static_cast<std::uint16_t>(port);
  return e;
}

std::string SocketAddress::to_string() const {
  return std::to_string((ipv4 >> 24) & 0xFF) + "." + std::to_string((ipv4 >> 16) & 0xFF) + "." +
         std::to_string((ipv4 >> 8) & 0xFF) + "." + std::to_string(ipv4 & 0xFF) + ":" + std::to_string(port);
}

SocketAddress resolve(const UdpEndpoint& endpoint) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* result = nullptr;
  const int rc = getaddrinfo(endpoint.host.c_str(), nullptr, &hints, &result);
  if (rc != 0 || result == nullptr) {
    throw LinkError("endpoint '" + endpoint.to_string() + "': cannot resolve host '" + endpoint.host +
                    "' to an IPv4 address: " + gai_strerror(rc));
  }
  sockaddr_in s{};
  std::memcpy(&s, result->ai_addr, sizeof(s));
  freeaddrinfo(result);
  SocketAddress a = from_sockaddr(s);
  a.port = endpoint.port;
  return a;
}

UdpSocket::UdpSocket(const SocketAddress& local) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw LinkError("cannot create a UDP socket: " + errno_text(errno));
  const sockaddr_in s = to_sockaddr(local);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&s), sizeof(s)) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw LinkError("cannot bind a UDP socket to " + local.to_string() + ": " + errno_text(e));
  }
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

UdpSocket::UdpSocket(UdpSocket&& other) noexcept : fd_(other.fd_), stats_(other.stats_), buffer_(std::move(other.buffer_)) {
  other.fd_ = -1;
}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    stats_ = other.stats_;
    buffer_ = std::move(other.buffer_);
    other.fd_ = -1;
  }
  return *this;
}

SendStatus UdpSocket::send_to(const std::uint8_t* data, std::size_t n, const SocketAddress& to) {
  const sockaddr_in s = to_sockaddr(to);
  const ssize_t sent = ::sendto(fd_, data, n, MSG_DONTWAIT | MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&s), sizeof(s));
  if (sent == static_cast<ssize_t>(n)) {
    ++stats_.datagrams_sent;
    stats_.bytes_sent += n;
    return SendStatus::kSent;
  }
  const int e = sent < 0 ? errno : EMSGSIZE;
  stats_.last_errno = e;
  if (e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS) {
    ++stats_.dropped_would_block;
    return SendStatus::kWouldBlock;
  }
  ++stats_.send_errors;
  return SendStatus::kError;
}

std::optional<Datagram> UdpSocket::receive(double timeout_s) {
  const int timeout_ms =
      std::isfinite(timeout_s) && timeout_s > 0 ? static_cast<int>(std::ceil(std::min(timeout_s, 3600.0) * 1000.0)) : 0;
  if (timeout_ms > 0) {  // without a wait the non-blocking recvfrom alone answers (one system call per datagram)
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, timeout_ms);
    if (ready <= 0) {
      if (ready < 0 && errno != EINTR) {
        ++stats_.receive_errors;
        stats_.last_errno = errno;
      }
      return std::nullopt;
    }
  }
  // One receive buffer per socket, sized for the largest datagram: a datagram costs a copy of its own
  // bytes, not a 64 kB allocation (a flood of small datagrams must stay cheap to drain).
  if (buffer_.size() != kMaxDatagramBytes) buffer_.resize(kMaxDatagramBytes);
  sockaddr_in from{};
  socklen_t from_len = sizeof(from);
  const ssize_t n = ::recvfrom(fd_, buffer_.data(), buffer_.size(), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from),
                               &from_len);
  if (n < 0) {
    // ECONNREFUSED here reports an earlier datagram nobody was listening for.
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      ++stats_.receive_errors;
      stats_.last_errno = errno;
    }
    return std::nullopt;
  }
  Datagram d;
  d.bytes.assign(buffer_.begin(), buffer_.begin() + n);
  d.from = from_sockaddr(from);
  ++stats_.datagrams_received;
  return d;
}

SocketAddress UdpSocket::local_address() const {
  sockaddr_in s{};
  socklen_t len = sizeof(s);
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&s), &len) != 0) return SocketAddress{};
  return from_sockaddr(s);
}

}  // namespace tidewatch::link
