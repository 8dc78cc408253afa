#pragma once
// Camera frames from the simulated vehicle to the controller over TCP on loopback.
//
// `tidewatch sim vehicle` listens on tcp:HOST:PORT (FrameServer); the controller connects (FrameClient)
// and receives one message per rendered frame. Wire format, little-endian:
//   0   'T' 'W' 'F' '1'       magic
//   4   u32 index             frame number
//   8   f64 time_s            simulation time the frame was rendered at (IEEE 754 binary64)
//   16  u32 width, 20 u32 height, 24 u32 channels (3 = B,G,R 8-bit; 1 = grey 8-bit)
//   28  u32 payload_bytes     = width * height * channels
//   32  payload               rows top to bottom, pixels left to right, channels interleaved
// TCP keeps the frames whole and in order; the controller's MAVLink commands go back over UDP.
#include <opencv2/core.hpp>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tidewatch/link/udp.hpp"

namespace tidewatch::link {

inline constexpr std::size_t kFrameHeaderBytes = 32;
inline constexpr std::uint32_t kMaxFrameSidePx = 16384;

struct FrameMessage {
  std::uint32_t index = 0;
  double time_s = 0.0;
  cv::Mat image;  ///< CV_8UC3 (BGR) or CV_8UC1
};

/// The 32-byte header of `frame` (throws std::invalid_argument for an unsupported image type).
std::vector<std::uint8_t> frame_header(const FrameMessage& frame);

struct FrameServerStats {
  std::uint64_t frames_sent = 0;     ///< frames handed to the socket completely
  std::uint64_t frames_dropped = 0;  ///< not sent: no client, the client went away, or an earlier frame was still in flight
  std::uint64_t stalls = 0;          ///< frames the client did not take within the timeout (finished later or dropped)
  std::uint64_t clients_accepted = 0;
  std::uint64_t disconnects = 0;     ///< clients lost on a send (closed, reset, died)
};

/// Serves frames to one controller at a time. A controller that stops reading (stopped, frozen, too
/// slow) is not dropped: the frame it did not take in time stays queued and is finished before the next
/// one, and frames rendered meanwhile are skipped. A controller that closed or died is dropped, and a
/// new one may connect.
class FrameServer {
 public:
  using Clock = std::chrono::steady_clock;

  /// Listens on `endpoint` (tcp:HOST:PORT, port 0 = ephemeral); throws LinkError.
  explicit FrameServer(const UdpEndpoint& endpoint);
  ~FrameServer();
  FrameServer(const FrameServer&) = delete;
  FrameServer& operator=(const FrameServer&) = delete;

  /// Accepts a controller if one is waiting, waiting at most `timeout_s`. True when one is connected.
  bool wait_for_client(double timeout_s);
  bool has_client() const { return client_ >= 0; }
  /// Sends one frame, waiting at most `timeout_s` for the socket to take it. True when the whole frame
  /// was handed over. False when there is no client (dropped), the client went away (dropped, the
  /// client is closed), the previous frame is still not taken (this one is dropped), or this frame was
  /// not taken completely in time (a stall: its rest is sent before the next frame).
  /// Throws std::invalid_argument for an unsupported image type.
  bool send(const FrameMessage& frame, double timeout_s);
  /// Bytes of a frame still waiting for the client.
  std::size_t queued_bytes() const { return tail_.size() - tail_sent_; }
  SocketAddress local_address() const;
  const FrameServerStats& stats() const { return stats_; }

 private:
  enum class Flush { kDone, kStalled, kGone };
  Flush flush(Clock::time_point deadline);
  void drop_client();
  int listen_fd_ = -1;
  int client_ = -1;
  std::vector<std::uint8_t> tail_;  ///< the frame in flight
  std::size_t tail_sent_ = 0;
  FrameServerStats stats_;
};

/// Reassembles frames from the stream's bytes however they were split: the receiving half of the
/// protocol without the socket. Holds only the bytes fed to it; a header is checked (magic, sides up to
/// kMaxFrameSidePx, 1 or 3 channels, payload_bytes = width x height x channels) as soon as it is complete.
class FrameDecoder {
 public:
  /// `name` names the stream in messages.
  explicit FrameDecoder(std::string name) : name_(std::move(name)) {}
  void feed(const std::uint8_t* data, std::size_t n);
  /// The next complete frame, or nullopt until more bytes arrive. Throws LinkError for a bad header.
  std::optional<FrameMessage> next();
  std::size_t pending_bytes() const { return pending_.size(); }

 private:
  std::string name_;
  std::vector<std::uint8_t> pending_;
};

/// The controller's end.
class FrameClient {
 public:
  /// Connects to tcp:HOST:PORT, waiting at most `timeout_s`; throws LinkError naming the endpoint.
  FrameClient(const UdpEndpoint& endpoint, double timeout_s);
  ~FrameClient();
  FrameClient(const FrameClient&) = delete;
  FrameClient& operator=(const FrameClient&) = delete;

  /// The next frame, waiting at most `timeout_s`; nullopt on timeout (a partly received frame is kept
  /// for the next call). Throws LinkError when the server closed the connection or sent a bad header.
  std::optional<FrameMessage> receive(double timeout_s);

 private:
  int fd_ = -1;
  std::string name_;
  FrameDecoder decoder_;
};

}  // namespace tidewatch::link
