#include "tidewatch/link/mavlink.hpp"

#include <string>

namespace tidewatch::link {

namespace {

constexpr MessageSpec kSpecs[] = {
    {Heartbeat::kId, Heartbeat::kCrcExtra, Heartbeat::kMinLength, Heartbeat::kMaxLength, "HEARTBEAT"},
    {ManualControl::kId, ManualControl::kCrcExtra, ManualControl::kMinLength, ManualControl::kMaxLength,
     "MANUAL_CONTROL"},
    {RcChannelsOverride::kId, RcChannelsOverride::kCrcExtra, RcChannelsOverride::kMinLength,
     RcChannelsOverride::kMaxLength, "RC_CHANNELS_OVERRIDE"},
};

// Little-endian field access; explicit byte arithmetic, so the host byte order does not matter.
void put_u8(std::uint8_t* p, std::uint8_t v) { p[0] = v; }
void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_i16(std::uint8_t* p, std::int16_t v) { put_u16(p, static_cast<std::uint16_t>(v)); }
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}
std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (static_cast<std::uint16_t>(p[1]) << 8));
}
std::int16_t get_i16(const std::uint8_t* p) { return static_cast<std::int16_t>(get_u16(p)); }
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}

}  // namespace

std::uint16_t crc16_mcrf4xx_accumulate(std::uint8_t byte, std::uint16_t crc) {
  // Byte-wise form of the reflected CCITT polynomial (as in the MAVLink reference implementation's
  // crc_accumulate); the tests check it against a bit-by-bit implementation.
  std::uint8_t tmp = static_cast<std::uint8_t>(byte ^ static_cast<std::uint8_t>(crc & 0xFF));
  tmp = static_cast<std::uint8_t>(tmp ^ static_cast<std::uint8_t>(tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (static_cast<std::uint16_t>(tmp) << 8) ^
                                    (static_cast<std::uint16_t>(tmp) << 3) ^ (tmp >> 4));
}

std::uint16_t crc16_mcrf4xx(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  for (std::size_t i = 0; i < n; ++i) crc = crc16_mcrf4xx_accumulate(data[i], crc);
  return crc;
}

const MessageSpec* find_message_spec(std::uint32_t id) {
  for (const MessageSpec& s : kSpecs) {
    if (s.id == id) return &s;
  }
  return nullptr;
}

// ---- messages -------------------------------------------------------------------------------

void Heartbeat::pack(std::uint8_t* out) const {
  put_u32(out + 0, custom_mode);
  put_u8(out + 4, type);
  put_u8(out + 5, autopilot);
  put_u8(out + 6, base_mode);
  put_u8(out + 7, system_status);
  put_u8(out + 8, mavlink_version);
}

Heartbeat Heartbeat::unpack(const std::uint8_t* in) {
  Heartbeat m;
  m.custom_mode = get_u32(in + 0);
  m.type = in[4];
  m.autopilot = in[5];
  m.base_mode = in[6];
  m.system_status = in[7];
  m.mavlink_version = in[8];
  return m;
}

void ManualControl::pack(std::uint8_t* out) const {
  put_i16(out + 0, x);
  put_i16(out + 2, y);
  put_i16(out + 4, z);
  put_i16(out + 6, r);
  put_u16(out + 8, buttons);
  put_u8(out + 10, target);
  put_u16(out + 11, buttons2);
  put_u8(out + 13, enabled_extensions);
  put_i16(out + 14, s);
  put_i16(out + 16, t);
  for (std::size_t i = 0; i < aux.size(); ++i) put_i16(out + 18 + 2 * i, aux[i]);
}

ManualControl ManualControl::unpack(const std::uint8_t* in) {
  ManualControl m;
  m.x = get_i16(in + 0);
  m.y = get_i16(in + 2);
  m.z = get_i16(in + 4);
  m.r = get_i16(in + 6);
  m.buttons = get_u16(in + 8);
  m.target = in[10];
  m.buttons2 = get_u16(in + 11);
  m.enabled_extensions = in[13];
  m.s = get_i16(in + 14);
  m.t = get_i16(in + 16);
  for (std::size_t i = 0; i < m.aux.size(); ++i) m.aux[i] = get_i16(in + 18 + 2 * i);
  return m;
}

void RcChannelsOverride::pack(std::uint8_t* out) const {
  for (std::size_t i = 0; i < 8; ++i) put_u16(out + 2 * i, chan_raw[i]);
  put_u8(out + 16, target_system);
  put_u8(out + 17, target_component);
  for (std::size_t i = 8; i < 18; ++i) put_u16(out + 18 + 2 * (i - 8), chan_raw[i]);
}

RcChannelsOverride RcChannelsOverride::unpack(const std::uint8_t* in) {
  RcChannelsOverride m;
  for (std::size_t i = 0; i < 8; ++i) m.chan_raw[i] = get_u16(in + 2 * i);
  m.target_system = in[16];
  m.target_component = in[17];
  for (std::size_t i = 8; i < 18; ++i) m.chan_raw[i] = get_u16(in + 18 + 2 * (i - 8));
  return m;
}

// ---- frames ---------------------------------------------------------------------------------

std::size_t truncated_length(const std::uint8_t* payload, std::size_t n) {
  while (n > 1 && payload[n - 1] == 0) --n;
  return n;
}

std::vector<std::uint8_t> encode_frame(const FrameHeader& header, std::uint32_t msgid, std::uint8_t crc_extra,
                                       const std::uint8_t* payload, std::size_t n) {
  if (n > kMavlinkMaxPayloadBytes) {
    throw std::invalid_argument("MAVLink payload of " + std::to_string(n) + " bytes; at most 255 fit a frame");
  }
  if (msgid > 0xFFFFFFu) {
    throw std::invalid_argument("MAVLink message id " + std::to_string(msgid) + " does not fit 24 bits");
  }
  const std::size_t len = n == 0 ? 0 : truncated_length(payload, n);
  std::vector<std::uint8_t> frame(kMavlinkHeaderBytes + len + kMavlinkChecksumBytes);
  frame[0] = kMavlinkStxV2;
  frame[1] = static_cast<std::uint8_t>(len);
  frame[2] = 0;  // incompat_flags: unsigned
  frame[3] = header.compat_flags;
  frame[4] = header.seq;
  frame[5] = header.sysid;
  frame[6] = header.compid;
  frame[7] = static_cast<std::uint8_t>(msgid & 0xFF);
  frame[8] = static_cast<std::uint8_t>((msgid >> 8) & 0xFF);
  frame[9] = static_cast<std::uint8_t>((msgid >> 16) & 0xFF);
  for (std::size_t i = 0; i < len; ++i) frame[kMavlinkHeaderBytes + i] = payload[i];
  std::uint16_t crc = crc16_mcrf4xx(frame.data() + 1, kMavlinkHeaderBytes - 1 + len);
  crc = crc16_mcrf4xx_accumulate(crc_extra, crc);
  frame[kMavlinkHeaderBytes + len] = static_cast<std::uint8_t>(crc & 0xFF);
  frame[kMavlinkHeaderBytes + len + 1] = static_cast<std::uint8_t>(crc >> 8);
  return frame;
}

// ---- parser ---------------------------------------------------------------------------------

void FrameParser::push(std::uint8_t byte, std::vector<Frame>& out) {
  pending_.push_back(byte);
  while (!pending_.empty()) {
    const std::uint8_t b = pending_.front();
    pending_.pop_front();
    step(b, out);
  }
}

std::vector<Frame> FrameParser::push(const std::uint8_t* data, std::size_t n) {
  std::vector<Frame> out;
  for (std::size_t i = 0; i < n; ++i) push(data[i], out);
  return out;
}

void FrameParser::reset() {
  stats_.discarded_bytes += buffer_.size() + pending_.size();
  buffer_.clear();
  pending_.clear();
  last_seq_.clear();
}

void FrameParser::step(std::uint8_t byte, std::vector<Frame>& out) {
  if (buffer_.empty()) {
    if (byte == kMavlinkStxV2) {
      buffer_.push_back(byte);
    } else {
      ++stats_.discarded_bytes;
    }
    return;
  }
  buffer_.push_back(byte);
  if (buffer_.size() == 3 && buffer_[2] != 0) {
    // Signed frames (bit 0) and flags of newer protocol revisions: not understood, so not accepted.
    ++stats_.rejected_incompat;
    reject_and_rescan();
    return;
  }
  if (buffer_.size() >= kMavlinkHeaderBytes &&
      buffer_.size() == kMavlinkHeaderBytes + buffer_[1] + kMavlinkChecksumBytes) {
    finish_frame(out);
  }
}

void FrameParser::finish_frame(std::vector<Frame>& out) {
  const std::size_t len = buffer_[1];
  const std::uint32_t msgid = static_cast<std::uint32_t>(buffer_[7]) | (static_cast<std::uint32_t>(buffer_[8]) << 8) |
                              (static_cast<std::uint32_t>(buffer_[9]) << 16);
  const MessageSpec* spec = find_message_spec(msgid);
  if (spec == nullptr) {
    ++stats_.unknown_messages;
    reject_and_rescan();
    return;
  }
  std::uint16_t crc = crc16_mcrf4xx(buffer_.data() + 1, kMavlinkHeaderBytes - 1 + len);
  crc = crc16_mcrf4xx_accumulate(spec->crc_extra, crc);
  const std::uint16_t wire = static_cast<std::uint16_t>(buffer_[kMavlinkHeaderBytes + len] |
                                                        (buffer_[kMavlinkHeaderBytes + len + 1] << 8));
  if (crc != wire) {
    ++stats_.crc_errors;
    reject_and_rescan();
    return;
  }
  Frame f;
  f.incompat_flags = buffer_[2];
  f.compat_flags = buffer_[3];
  f.seq = buffer_[4];
  f.sysid = buffer_[5];
  f.compid = buffer_[6];
  f.msgid = msgid;
  f.payload.assign(buffer_.begin() + kMavlinkHeaderBytes, buffer_.begin() + static_cast<long>(kMavlinkHeaderBytes + len));
  buffer_.clear();

  const std::uint16_t key = static_cast<std::uint16_t>((f.sysid << 8) | f.compid);
  auto it = last_seq_.find(key);
  if (it != last_seq_.end()) {
    stats_.sequence_gaps += static_cast<std::uint8_t>(f.seq - it->second - 1);
    it->second = f.seq;
  } else {
    last_seq_.emplace(key, f.seq);
  }
  ++stats_.frames_ok;
  out.push_back(std::move(f));
}

void FrameParser::reject_and_rescan() {
  // The start byte was not the start of a frame: drop it and look again from the next byte,
  // before any byte not yet examined.
  ++stats_.discarded_bytes;
  pending_.insert(pending_.begin(), buffer_.begin() + 1, buffer_.end());
  buffer_.clear();
}

}  // namespace tidewatch::link
