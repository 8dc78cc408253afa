#pragma once
// One MAVLink parser per sender on a datagram socket, as the vehicle side of the link keeps them.
//
// A stream parser shared by every sender lets any one sender break the others' frames: a datagram that
// ends in a spurious start byte and a large length holds the next sender's frames inside a candidate
// frame until enough bytes arrived to reject it. Keyed by sender address, each parser sees only its own
// sender's bytes, so a flood of garbage or header-only datagrams from one address costs only the time to
// reject it and never delays a frame from another address.
//
// The table is bounded (`max_senders`); when a new sender arrives at a full table the least recently
// heard sender that has never produced a valid frame is evicted first, and only when every sender has
// spoken valid MAVLink the least recently heard one. A flood from many addresses therefore cannot push a
// verified controller out. An evicted sender loses at most the frame it was in the middle of.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tidewatch/link/mavlink.hpp"
#include "tidewatch/link/udp.hpp"

namespace tidewatch::link {

/// A sender's state as the table sees it.
struct SenderInfo {
  SocketAddress address;
  bool verified = false;              ///< has produced at least one valid frame
  std::uint64_t datagrams = 0;        ///< received from this sender while it is in the table
  std::uint64_t frames_ok = 0;        ///< valid frames from it
  std::uint64_t last_heard = 0;       ///< order of its last datagram (larger = more recent)
};

/// Totals over every sender, including evicted ones.
struct SenderParserStats {
  ParserStats parser;                 ///< summed parser counters
  std::uint64_t datagrams = 0;
  std::uint64_t senders_seen = 0;     ///< distinct table entries created
  std::uint64_t evictions = 0;
  std::uint64_t evicted_verified = 0;  ///< evictions of a sender that had spoken valid MAVLink
};

class SenderParsers {
 public:
  /// Throws std::invalid_argument when max_senders is 0.
  explicit SenderParsers(std::size_t max_senders = 16);

  /// Parses one datagram with its sender's parser; returns the valid frames completed by it.
  std::vector<Frame> push(const SocketAddress& from, const std::uint8_t* data, std::size_t n);
  std::vector<Frame> push(const SocketAddress& from, const std::vector<std::uint8_t>& data) {
    return push(from, data.data(), data.size());
  }

  /// True if `address` is in the table and has produced a valid frame.
  bool verified(const SocketAddress& address) const;
  /// The senders in the table that have produced a valid frame, most recently heard first.
  std::vector<SocketAddress> verified_senders() const;
  /// Every sender in the table (at most max_senders).
  std::vector<SenderInfo> senders() const;
  std::size_t size() const { return entries_.size(); }
  std::size_t max_senders() const { return max_senders_; }
  /// Counters over all senders, including the evicted ones.
  SenderParserStats stats() const;

 private:
  struct Entry {
    SenderInfo info;
    FrameParser parser;
  };
  Entry& entry_for(const SocketAddress& from);
  void evict_one();

  std::size_t max_senders_;
  std::vector<Entry> entries_;      ///< small (max_senders), searched linearly
  ParserStats evicted_parsers_;     ///< counters of parsers already evicted
  std::uint64_t clock_ = 0;
  std::uint64_t datagrams_ = 0;
  std::uint64_t senders_seen_ = 0;
  std::uint64_t evictions_ = 0;
  std::uint64_t evicted_verified_ = 0;
};

}  // namespace tidewatch::link
