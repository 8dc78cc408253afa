#pragma once
// MAVLink 2 framing and the three messages tidewatch speaks to a vehicle, written by hand
// (no MAVLink library is packaged in Debian). See docs/mavlink.md.
//
// Frame (MAVLink 2, unsigned):
//   0    STX 0xFD
//   1    payload length n (after MAVLink 2 trailing-zero truncation)
//   2    incompat_flags (0: tidewatch neither sends nor accepts signed frames)
//   3    compat_flags
//   4    sequence
//   5    system id of the sender
//   6    component id of the sender
//   7-9  message id, 24 bit little-endian
//   10.. payload (n bytes, fields little-endian, ordered by type size, extensions last)
//   n+10 checksum, little-endian: CRC-16/MCRF4XX over bytes 1 .. n+9 followed by CRC_EXTRA
//
// Field orders and CRC_EXTRA values were checked against mavlink/mavlink
// message_definitions/v1.0/minimal.xml (HEARTBEAT) and common.xml (MANUAL_CONTROL, RC_CHANNELS_OVERRIDE).
#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <stdexcept>
#include <vector>

namespace tidewatch::link {

inline constexpr std::uint8_t kMavlinkStxV2 = 0xFD;
inline constexpr std::size_t kMavlinkHeaderBytes = 10;   ///< STX .. msgid
inline constexpr std::size_t kMavlinkChecksumBytes = 2;
inline constexpr std::size_t kMavlinkSignatureBytes = 13;  ///< present when incompat_flags bit 0 is set
inline constexpr std::size_t kMavlinkMaxPayloadBytes = 255;
inline constexpr std::uint8_t kMavlinkIncompatSigned = 0x01;

/// One step of CRC-16/MCRF4XX (the "X.25" checksum of MAVLink): reflected polynomial 0x1021
/// (0x8408), initial value 0xFFFF, no final xor.
std::uint16_t crc16_mcrf4xx_accumulate(std::uint8_t byte, std::uint16_t crc);
/// CRC-16/MCRF4XX of `n` bytes, continuing from `crc` (0xFFFF to start).
std::uint16_t crc16_mcrf4xx(const std::uint8_t* data, std::size_t n, std::uint16_t crc = 0xFFFF);

/// Per-message constants needed to frame and check a message.
struct MessageSpec {
  std::uint32_t id;
  std::uint8_t crc_extra;     ///< seed byte derived from the message definition
  std::uint8_t min_length;    ///< base (non-extension) payload bytes
  std::uint8_t max_length;    ///< with every extension field
  const char* name;
};
/// The spec of a message tidewatch knows (0, 69, 70), or nullptr.
const MessageSpec* find_message_spec(std::uint32_t id);

// ---- messages -------------------------------------------------------------------------------

/// MAV_TYPE / MAV_AUTOPILOT / MAV_STATE / MAV_COMPONENT values used here (minimal.xml).
inline constexpr std::uint8_t kMavTypeSubmarine = 12;
inline constexpr std::uint8_t kMavTypeGcs = 6;
inline constexpr std::uint8_t kMavAutopilotArdupilotmega = 3;
inline constexpr std::uint8_t kMavAutopilotInvalid = 8;
inline constexpr std::uint8_t kMavStateActive = 4;
inline constexpr std::uint8_t kMavCompIdAutopilot1 = 1;
inline constexpr std::uint8_t kMavCompIdMissionplanner = 190;
inline constexpr std::uint8_t kMavlinkVersion = 3;  ///< the uint8_t_mavlink_version field of HEARTBEAT

/// HEARTBEAT (id 0, CRC_EXTRA 50). Wire order: custom_mode, type, autopilot, base_mode,
/// system_status, mavlink_version (9 bytes).
struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  static constexpr std::uint8_t kCrcExtra = 50;
  static constexpr std::uint8_t kMinLength = 9;
  static constexpr std::uint8_t kMaxLength = 9;

  std::uint32_t custom_mode = 0;
  std::uint8_t type = kMavTypeGcs;
  std::uint8_t autopilot = kMavAutopilotInvalid;
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = kMavStateActive;
  std::uint8_t mavlink_version = kMavlinkVersion;

  void pack(std::uint8_t* out) const;             ///< writes kMaxLength bytes
  static Heartbeat unpack(const std::uint8_t* in);  ///< reads kMaxLength bytes (zero-extended)
};

/// MANUAL_CONTROL (id 69, CRC_EXTRA 243). Base wire order: x, y, z, r (int16), buttons (uint16),
/// target (uint8) = 11 bytes; extensions in definition order: buttons2 (uint16),
/// enabled_extensions (uint8), s, t, aux1..aux6 (int16) = 30 bytes.
/// Axes are -1000..1000; INT16_MAX marks an axis invalid. ArduSub reads z as 0..1000, 500 neutral.
struct ManualControl {
  static constexpr std::uint32_t kId = 69;
  static constexpr std::uint8_t kCrcExtra = 243;
  static constexpr std::uint8_t kMinLength = 11;
  static constexpr std::uint8_t kMaxLength = 30;
  static constexpr std::int16_t kInvalidAxis = INT16_MAX;

  std::int16_t x = 0;
  std::int16_t y = 0;
  std::int16_t z = 0;
  std::int16_t r = 0;
  std::uint16_t buttons = 0;
  std::uint8_t target = 0;
  // extensions
  std::uint16_t buttons2 = 0;
  std::uint8_t enabled_extensions = 0;
  std::int16_t s = 0;
  std::int16_t t = 0;
  std::array<std::int16_t, 6> aux{};

  void pack(std::uint8_t* out) const;
  static ManualControl unpack(const std::uint8_t* in);
};

/// RC_CHANNELS_OVERRIDE (id 70, CRC_EXTRA 124). Base wire order: chan1_raw..chan8_raw (uint16),
/// target_system, target_component (uint8) = 18 bytes; extensions chan9_raw..chan18_raw = 38 bytes.
/// Channels 1-8: UINT16_MAX = ignore, 0 = release to the RC radio.
/// Channels 9-18: 0 or UINT16_MAX = ignore, UINT16_MAX-1 = release.
struct RcChannelsOverride {
  static constexpr std::uint32_t kId = 70;
  static constexpr std::uint8_t kCrcExtra = 124;
  static constexpr std::uint8_t kMinLength = 18;
  static constexpr std::uint8_t kMaxLength = 38;
  static constexpr std::uint16_t kIgnoreLow = UINT16_MAX;  ///< "ignore" for channels 1-8
  static constexpr std::uint16_t kIgnoreHigh = 0;          ///< "ignore" for channels 9-18

  /// chan_raw[0] is channel 1. Defaults: every channel ignored.
  std::array<std::uint16_t, 18> chan_raw = {kIgnoreLow, kIgnoreLow, kIgnoreLow, kIgnoreLow, kIgnoreLow, kIgnoreLow,
                                            kIgnoreLow, kIgnoreLow, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;

  void pack(std::uint8_t* out) const;
  static RcChannelsOverride unpack(const std::uint8_t* in);
};

// ---- frames ---------------------------------------------------------------------------------

/// A frame as received: header fields and the payload exactly as on the wire (possibly truncated).
struct Frame {
  std::uint8_t incompat_flags = 0;
  std::uint8_t compat_flags = 0;
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint32_t msgid = 0;
  std::vector<std::uint8_t> payload;
};

/// Header fields the sender chooses.
struct FrameHeader {
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint8_t compat_flags = 0;
};

/// MAVLink 2 truncation: the length of `payload` without its trailing zero bytes, but at least 1
/// (the first payload byte is never removed).
std::size_t truncated_length(const std::uint8_t* payload, std::size_t n);

/// Frames a raw payload: truncates trailing zeros, writes header, payload and checksum.
/// Throws std::invalid_argument if `n` > 255 or msgid does not fit 24 bits.
std::vector<std::uint8_t> encode_frame(const FrameHeader& header, std::uint32_t msgid, std::uint8_t crc_extra,
                                       const std::uint8_t* payload, std::size_t n);

/// Frames a message.
template <class Message>
std::vector<std::uint8_t> encode(const Message& message, const FrameHeader& header) {
  std::array<std::uint8_t, Message::kMaxLength> payload{};
  message.pack(payload.data());
  return encode_frame(header, Message::kId, Message::kCrcExtra, payload.data(), payload.size());
}

/// The message in `frame` if its id matches; the payload is zero-extended to the full length
/// (bytes beyond it, from a newer definition, are ignored).
template <class Message>
std::optional<Message> decode(const Frame& frame) {
  if (frame.msgid != Message::kId) return std::nullopt;
  std::array<std::uint8_t, Message::kMaxLength> payload{};
  const std::size_t n = frame.payload.size() < payload.size() ? frame.payload.size() : payload.size();
  for (std::size_t i = 0; i < n; ++i) payload[i] = frame.payload[i];
  return Message::unpack(payload.data());
}

/// Numbers the frames one sender emits (the sequence byte wraps at 256).
class FrameEncoder {
 public:
  FrameEncoder(std::uint8_t sysid, std::uint8_t compid) : sysid_(sysid), compid_(compid) {}
  template <class Message>
  std::vector<std::uint8_t> encode(const Message& message) {
    return link::encode(message, FrameHeader{seq_++, sysid_, compid_, 0});
  }
  std::uint8_t next_seq() const { return seq_; }
  std::uint8_t sysid() const { return sysid_; }
  std::uint8_t compid() const { return compid_; }

 private:
  std::uint8_t sysid_;
  std::uint8_t compid_;
  std::uint8_t seq_ = 0;
};

/// What a parser has seen. Every byte that does not end up in a valid frame is counted once in
/// discarded_bytes.
struct ParserStats {
  std::uint64_t frames_ok = 0;          ///< frames returned
  std::uint64_t crc_errors = 0;         ///< known message id, checksum mismatch
  std::uint64_t unknown_messages = 0;   ///< message id without a known CRC_EXTRA (cannot be checked)
  std::uint64_t rejected_incompat = 0;  ///< incompat_flags set (signed or newer frames)
  std::uint64_t discarded_bytes = 0;    ///< bytes skipped while looking for a start byte or after a bad frame
  std::uint64_t sequence_gaps = 0;      ///< frames missing according to the senders' sequence numbers
  std::uint64_t frames_dropped() const { return crc_errors + unknown_messages + rejected_incompat; }
};

/// Streaming MAVLink 2 parser, one byte at a time. After a bad frame (wrong checksum, unknown id,
/// unsupported flags) it resumes the search for a start byte at the byte after the rejected
/// start byte, so a spurious 0xFD in garbage cannot swallow a good frame that follows.
class FrameParser {
 public:
  /// Feeds one byte; appends to `out` every frame this byte completes (more than one is possible
  /// when the byte ends a re-scan after a rejected frame).
  void push(std::uint8_t byte, std::vector<Frame>& out);
  /// Feeds a buffer; returns every valid frame completed in it, in order.
  std::vector<Frame> push(const std::uint8_t* data, std::size_t n);
  std::vector<Frame> push(const std::vector<std::uint8_t>& data) { return push(data.data(), data.size()); }
  const ParserStats& stats() const { return stats_; }
  /// Bytes buffered of a frame not yet complete.
  std::size_t pending_bytes() const { return buffer_.size(); }
  /// Forgets a partial frame (counted as discarded) and the senders' sequence numbers.
  void reset();

 private:
  void step(std::uint8_t byte, std::vector<Frame>& out);
  void finish_frame(std::vector<Frame>& out);
  void reject_and_rescan();

  std::vector<std::uint8_t> buffer_;   ///< bytes of the candidate frame, starting with STX
  std::deque<std::uint8_t> pending_;   ///< bytes still to examine (re-scan after a rejected frame)
  std::map<std::uint16_t, std::uint8_t> last_seq_;  ///< (sysid << 8 | compid) -> last sequence
  ParserStats stats_;
};

}  // namespace tidewatch::link
