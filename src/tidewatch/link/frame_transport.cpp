#include "tidewatch/link/frame_transport.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace tidewatch::link {

namespace {

using Clock = FrameServer::Clock;

Clock::time_point deadline_after(double timeout_s) {
  const double t = std::isfinite(timeout_s) && timeout_s > 0 ? std::min(timeout_s, 3600.0) : 0.0;
  return Clock::now() + std::chrono::microseconds(static_cast<long long>(t * 1e6));
}

int remaining_ms(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return left > 0 ? static_cast<int>(left) : 0;
}

void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}

sockaddr_in to_sockaddr(const SocketAddress& a) {
  sockaddr_in s{};
  s.sin_family = AF_INET;
  s.sin_addr.s_addr = htonl(a.ipv4);
  s.sin_port = htons(a.port);
  return s;
}

void set_nonblocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL, 0) | O_NONBLOCK); }

}  // namespace

std::vector<std::uint8_t> frame_header(const FrameMessage& frame) {
  if (frame.image.empty() || (frame.image.type() != CV_8UC3 && frame.image.type() != CV_8UC1)) {
    throw std::invalid_argument("frame transport: expected a non-empty CV_8UC3 or CV_8UC1 image");
  }
  std::vector<std::uint8_t> h(kFrameHeaderBytes, 0);
  h[0] = 'T';
  h[1] = 'W';
  h[2] = 'F';
  h[3] = '1';
  put_u32(&h[4], frame.index);
  std::uint64_t bits = 0;
  static_assert(sizeof(bits) == sizeof(frame.time_s), "binary64");
  std::memcpy(&bits, &frame.time_s, sizeof(bits));
  put_u32(&h[8], static_cast<std::uint32_t>(bits & 0xFFFFFFFFu));
  put_u32(&h[12], static_cast<std::uint32_t>(bits >> 32));
  const auto channels = static_cast<std::uint32_t>(frame.image.channels());
  put_u32(&h[16], static_cast<std::uint32_t>(frame.image.cols));
  put_u32(&h[20], static_cast<std::uint32_t>(frame.image.rows));
  put_u32(&h[24], channels);
  put_u32(&h[28], static_cast<std::uint32_t>(frame.image.total()) * channels);
  return h;
}

// ---- server -----------------------------------------------------------------------------------

FrameServer::FrameServer(const UdpEndpoint& endpoint) {
  const SocketAddress at = resolve(endpoint);
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw LinkError("cannot create a TCP socket: " + std::string(std::strerror(errno)));
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  const sockaddr_in s = to_sockaddr(at);
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&s), sizeof(s)) != 0 || ::listen(listen_fd_, 1) != 0) {
    const int e = errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw LinkError("cannot listen on " + endpoint.to_string() + ": " + std::strerror(e));
  }
}

FrameServer::~FrameServer() {
  drop_client();
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

void FrameServer::drop_client() {
  if (client_ >= 0) ::close(client_);
  client_ = -1;
  tail_.clear();
  tail_sent_ = 0;
}

bool FrameServer::wait_for_client(double timeout_s) {
  if (client_ >= 0) return true;
  pollfd p{listen_fd_, POLLIN, 0};
  if (::poll(&p, 1, remaining_ms(deadline_after(timeout_s))) <= 0) return false;
  const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (fd < 0) return false;
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  client_ = fd;
  ++stats_.clients_accepted;
  return true;
}

FrameServer::Flush FrameServer::flush(Clock::time_point deadline) {
  while (tail_sent_ < tail_.size()) {
    const ssize_t n = ::send(client_, tail_.data() + tail_sent_, tail_.size() - tail_sent_, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      tail_sent_ += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd p{client_, POLLOUT, 0};
      if (::poll(&p, 1, remaining_ms(deadline)) > 0) continue;  // writable, or an error the next send reports
      return Flush::kStalled;  // the client does not read: keep the rest of the frame for later
    }
    return Flush::kGone;  // EPIPE, ECONNRESET, ...: the controller closed or died
  }
  if (!tail_.empty()) ++stats_.frames_sent;  // the frame in flight is now complete
  tail_.clear();
  tail_sent_ = 0;
  return Flush::kDone;
}

bool FrameServer::send(const FrameMessage& frame, double timeout_s) {
  const std::vector<std::uint8_t> header = frame_header(frame);  // throws for a bad image before anything changes
  if (client_ < 0) {
    ++stats_.frames_dropped;
    return false;
  }
  const auto deadline = deadline_after(timeout_s);
  // 1. The rest of an earlier frame first: the stream must stay framed.
  Flush f = flush(deadline);
  if (f == Flush::kStalled) {
    ++stats_.frames_dropped;  // still busy with the previous frame: this one is skipped
    return false;
  }
  if (f == Flush::kDone) {
    // 2. This frame, as one buffer, so whatever the socket does not take in time stays queued.
    const cv::Mat image = frame.image.isContinuous() ? frame.image : frame.image.clone();
    const std::size_t image_bytes = image.total() * image.elemSize();
    tail_.resize(header.size() + image_bytes);
    std::memcpy(tail_.data(), header.data(), header.size());
    std::memcpy(tail_.data() + header.size(), image.data, image_bytes);
    tail_sent_ = 0;
    f = flush(deadline);
    if (f == Flush::kDone) return true;
    if (f == Flush::kStalled) {
      ++stats_.stalls;
      return false;
    }
  }
  // The controller went away (closed, reset or died); a new one may connect (accept_client).
  drop_client();
  ++stats_.frames_dropped;
  ++stats_.disconnects;
  return false;
}

SocketAddress FrameServer::local_address() const {
  sockaddr_in s{};
  socklen_t len = sizeof(s);
  if (::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&s), &len) != 0) return SocketAddress{};
  return SocketAddress{ntohl(s.sin_addr.s_addr), ntohs(s.sin_port)};
}

// ---- client -----------------------------------------------------------------------------------

FrameClient::FrameClient(const UdpEndpoint& endpoint, double timeout_s)
    : name_(endpoint.to_string()), decoder_(name_) {
  const SocketAddress at = resolve(endpoint);
  const auto deadline = deadline_after(timeout_s);
  int last_error = 0;
  // Retry until the deadline: the server may not be listening yet.
  do {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw LinkError("cannot create a TCP socket: " + std::string(std::strerror(errno)));
    const sockaddr_in s = to_sockaddr(at);
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&s), sizeof(s)) == 0) {
      set_nonblocking(fd_);
      const int one = 1;
      ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
      return;
    }
    last_error = errno;
    ::close(fd_);
    fd_ = -1;
    pollfd none{-1, 0, 0};
    ::poll(&none, 0, std::min(50, remaining_ms(deadline)));
  } while (Clock::now() < deadline);
  throw LinkError("cannot connect to frames at " + name_ + ": " + std::strerror(last_error));
}

FrameClient::~FrameClient() {
  if (fd_ >= 0) ::close(fd_);
}

void FrameDecoder::feed(const std::uint8_t* data, std::size_t n) { pending_.insert(pending_.end(), data, data + n); }

std::optional<FrameMessage> FrameDecoder::next() {
  if (pending_.size() < kFrameHeaderBytes) return std::nullopt;
  const std::uint8_t* h = pending_.data();
  if (h[0] != 'T' || h[1] != 'W' || h[2] != 'F' || h[3] != '1') {
    throw LinkError("frames from " + name_ + ": bad magic (not a tidewatch frame stream)");
  }
  const std::uint32_t width = get_u32(h + 16), height = get_u32(h + 20), channels = get_u32(h + 24);
  const std::uint32_t bytes = get_u32(h + 28);
  if (width == 0 || height == 0 || width > kMaxFrameSidePx || height > kMaxFrameSidePx ||
      (channels != 1 && channels != 3) ||
      static_cast<std::uint64_t>(bytes) != static_cast<std::uint64_t>(width) * height * channels) {
    throw LinkError("frames from " + name_ + ": bad header (" + std::to_string(width) + "x" + std::to_string(height) +
                    "x" + std::to_string(channels) + ", " + std::to_string(bytes) + " bytes)");
  }
  if (pending_.size() < kFrameHeaderBytes + bytes) return std::nullopt;
  FrameMessage f;
  f.index = get_u32(h + 4);
  const std::uint64_t bits = static_cast<std::uint64_t>(get_u32(h + 8)) | (static_cast<std::uint64_t>(get_u32(h + 12)) << 32);
  std::memcpy(&f.time_s, &bits, sizeof(bits));
  f.image.create(static_cast<int>(height), static_cast<int>(width), channels == 3 ? CV_8UC3 : CV_8UC1);
  std::memcpy(f.image.data, pending_.data() + kFrameHeaderBytes, bytes);
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<long>(kFrameHeaderBytes + bytes));
  return f;
}

std::optional<FrameMessage> FrameClient::receive(double timeout_s) {
  const auto deadline = deadline_after(timeout_s);
  std::vector<std::uint8_t> chunk(1 << 16);
  while (true) {
    if (auto f = decoder_.next()) return f;
    const ssize_t n = ::recv(fd_, chunk.data(), chunk.size(), MSG_DONTWAIT);
    if (n > 0) {
      decoder_.feed(chunk.data(), static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) throw LinkError("frames from " + name_ + ": the server closed the connection");
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      throw LinkError("frames from " + name_ + ": " + std::strerror(errno));
    }
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, remaining_ms(deadline)) <= 0) return std::nullopt;
  }
}

}  // namespace tidewatch::link
