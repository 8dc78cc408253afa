#include <gtest/gtest.h>

#include <random>

#include "link/mavlink_reference.hpp"
#include "tidewatch/link/mavlink.hpp"

namespace tidewatch::link {
namespace {

using Bytes = std::vector<std::uint8_t>;

int extra_of(std::uint32_t id) {
  switch (id) {
    case 0: return 50;
    case 69: return 243;
    case 70: return 124;
    default: return -1;
  }
}

Bytes with_crc(Bytes body, std::uint8_t extra) {
  const std::uint16_t crc = reference::frame_crc(body, extra);
  body.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  body.push_back(static_cast<std::uint8_t>(crc >> 8));
  return body;
}

// ---- checksum -------------------------------------------------------------------------------

TEST(MavlinkCrc, CheckValueOf123456789) {
  const Bytes digits = reference::bytes_of("123456789");
  EXPECT_EQ(reference::crc_bitwise(digits), 0x6F91);  // the catalogued check value of CRC-16/MCRF4XX
  EXPECT_EQ(crc16_mcrf4xx(digits.data(), digits.size()), 0x6F91);
}

TEST(MavlinkCrc, MatchesBitwiseReferenceOnRandomData) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 300);
  for (int trial = 0; trial < 500; ++trial) {
    Bytes data(static_cast<std::size_t>(len(rng)));
    for (auto& b : data) b = static_cast<std::uint8_t>(byte(rng));
    const std::uint16_t seed = static_cast<std::uint16_t>(byte(rng) << 8 | byte(rng));
    ASSERT_EQ(crc16_mcrf4xx(data.data(), data.size(), seed), reference::crc_bitwise(data, seed)) << "trial " << trial;
  }
}

// CRC_EXTRA depends on the message name and the base fields in wire order, so reproducing the
// published values from the field list checks both the constants and the field order we serialise.
TEST(MavlinkCrc, CrcExtraFromTheMessageDefinitions) {
  EXPECT_EQ(reference::crc_extra("HEARTBEAT", {{"uint32_t", "custom_mode"},
                                               {"uint8_t", "type"},
                                               {"uint8_t", "autopilot"},
                                               {"uint8_t", "base_mode"},
                                               {"uint8_t", "system_status"},
                                               {"uint8_t", "mavlink_version"}}),
            Heartbeat::kCrcExtra);
  EXPECT_EQ(Heartbeat::kCrcExtra, 50);
  EXPECT_EQ(reference::crc_extra("MANUAL_CONTROL", {{"int16_t", "x"},
                                                    {"int16_t", "y"},
                                                    {"int16_t", "z"},
                                                    {"int16_t", "r"},
                                                    {"uint16_t", "buttons"},
                                                    {"uint8_t", "target"}}),
            ManualControl::kCrcExtra);
  EXPECT_EQ(ManualControl::kCrcExtra, 243);
  std::vector<std::pair<std::string, std::string>> rc;
  for (int i = 1; i <= 8; ++i) rc.emplace_back("uint16_t", "chan" + std::to_string(i) + "_raw");
  rc.emplace_back("uint8_t", "target_system");
  rc.emplace_back("uint8_t", "target_component");
  EXPECT_EQ(reference::crc_extra("RC_CHANNELS_OVERRIDE", rc), RcChannelsOverride::kCrcExtra);
  EXPECT_EQ(RcChannelsOverride::kCrcExtra, 124);
  for (std::uint32_t id : {0u, 69u, 70u}) {
    const MessageSpec* s = find_message_spec(id);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->crc_extra, extra_of(id));
  }
  EXPECT_EQ(find_message_spec(1), nullptr);
}

// ---- hand-computed frames -------------------------------------------------------------------

TEST(MavlinkFrame, ManualControlBytes) {
  ManualControl m;
  m.x = 1000;   // 0x03E8
  m.y = -1;     // 0xFFFF
  m.z = 500;    // 0x01F4
  m.r = -250;   // 0xFF06
  m.buttons = 0x0102;
  m.target = 1;
  const Bytes frame = encode(m, FrameHeader{7, 255, 190, 0});
  // Wire order x, y, z, r, buttons, target; the all-zero extensions are truncated away.
  const Bytes expected = with_crc({0xFD, 11, 0x00, 0x00, 7, 0xFF, 0xBE, 69, 0x00, 0x00,  // header
                                   0xE8, 0x03, 0xFF, 0xFF, 0xF4, 0x01, 0x06, 0xFF, 0x02, 0x01, 0x01},
                                  243);
  EXPECT_EQ(frame, expected);
}

TEST(MavlinkFrame, HeartbeatBytes) {
  Heartbeat hb;  // defaults: a ground station
  hb.custom_mode = 0x12345678;
  const Bytes frame = encode(hb, FrameHeader{200, 255, 190, 0});
  const Bytes expected = with_crc({0xFD, 9, 0, 0, 200, 255, 190, 0, 0, 0,  //
                                   0x78, 0x56, 0x34, 0x12, 6 /*GCS*/, 8 /*INVALID*/, 0, 4 /*ACTIVE*/, 3},
                                  50);
  EXPECT_EQ(frame, expected);
}

TEST(MavlinkFrame, RcOverrideBytesWithExtensionChannel) {
  RcChannelsOverride m;
  m.chan_raw[0] = 1500;  // 0x05DC
  m.chan_raw[4] = 1900;  // 0x076C
  m.chan_raw[9] = 1234;  // channel 10, an extension: 0x04D2
  m.target_system = 1;
  m.target_component = 1;
  const Bytes frame = encode(m, FrameHeader{0, 255, 190, 0});
  Bytes body = {0xFD, 0, 0, 0, 0, 255, 190, 70, 0, 0};
  const Bytes payload = {0xDC, 0x05, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x6C, 0x07, 0xFF, 0xFF, 0xFF, 0xFF,
                         0xFF, 0xFF, 0x01, 0x01, 0x00, 0x00, 0xD2, 0x04};  // chan9 = 0, chan10 = 1234, rest 0: cut
  body[1] = static_cast<std::uint8_t>(payload.size());
  body.insert(body.end(), payload.begin(), payload.end());
  EXPECT_EQ(frame, with_crc(body, 124));
}

TEST(MavlinkFrame, TruncationKeepsTheFirstByte) {
  ManualControl zero;  // every field 0
  const Bytes f = encode(zero, FrameHeader{});
  ASSERT_EQ(f.size(), 10u + 1u + 2u);
  EXPECT_EQ(f[1], 1);
  EXPECT_EQ(f[10], 0);
  ManualControl partial;
  partial.x = 5;
  partial.r = 0x0100;  // low byte 0, high byte 1: the last non-zero payload byte is index 7
  const Bytes g = encode(partial, FrameHeader{});
  EXPECT_EQ(g[1], 8);
  const Bytes payload = {1, 2, 0, 0, 0};
  EXPECT_EQ(truncated_length(payload.data(), payload.size()), 2u);
}

TEST(MavlinkFrame, TruncatedPayloadIsZeroExtended) {
  ManualControl m;
  m.x = -300;
  m.z = 700;
  Frame f;
  f.msgid = 69;
  f.payload = {0xD4, 0xFE, 0x00, 0x00, 0xBC, 0x02};  // x, y, z only
  const auto d = decode<ManualControl>(f);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->x, -300);
  EXPECT_EQ(d->z, 700);
  EXPECT_EQ(d->r, 0);
  EXPECT_EQ(d->target, 0);
  EXPECT_EQ(d->aux[5], 0);
  f.payload.clear();  // length 0 (some encoders send it for an all-zero message)
  EXPECT_EQ(decode<ManualControl>(f)->x, 0);
  f.msgid = 0;
  EXPECT_FALSE(decode<ManualControl>(f).has_value());
  f.payload.assign(300, 0xFF);  // longer than the definition (a newer one): extra bytes ignored
  f.msgid = 70;
  EXPECT_EQ(decode<RcChannelsOverride>(f)->chan_raw[17], 0xFFFF);
}

TEST(MavlinkFrame, RejectsOversizedPayloadAndWideId) {
  const Bytes big(256, 1);
  EXPECT_THROW(encode_frame(FrameHeader{}, 0, 50, big.data(), big.size()), std::invalid_argument);
  EXPECT_THROW(encode_frame(FrameHeader{}, 1u << 24, 50, big.data(), 1), std::invalid_argument);
}

// ---- round trips ----------------------------------------------------------------------------

ManualControl random_manual_control(std::mt19937& rng) {
  std::uniform_int_distribution<int> axis(-1000, 1000), u16(0, 65535), u8(0, 255), coin(0, 3);
  ManualControl m;
  m.x = static_cast<std::int16_t>(axis(rng));
  m.y = static_cast<std::int16_t>(coin(rng) == 0 ? 0 : axis(rng));
  m.z = static_cast<std::int16_t>(coin(rng) == 0 ? ManualControl::kInvalidAxis : axis(rng));
  m.r = static_cast<std::int16_t>(axis(rng));
  m.buttons = static_cast<std::uint16_t>(u16(rng));
  m.target = static_cast<std::uint8_t>(u8(rng));
  if (coin(rng) == 0) {
    m.buttons2 = static_cast<std::uint16_t>(u16(rng));
    m.enabled_extensions = static_cast<std::uint8_t>(u8(rng) & 3);
    m.s = static_cast<std::int16_t>(axis(rng));
    m.t = static_cast<std::int16_t>(axis(rng));
    m.aux[static_cast<std::size_t>(coin(rng))] = static_cast<std::int16_t>(axis(rng));
  }
  return m;
}

RcChannelsOverride random_rc(std::mt19937& rng) {
  std::uniform_int_distribution<int> pulse(1100, 1900), u8(0, 255), coin(0, 2);
  RcChannelsOverride m;
  for (std::size_t i = 0; i < 18; ++i) {
    if (coin(rng) != 0) m.chan_raw[i] = static_cast<std::uint16_t>(pulse(rng));
  }
  m.target_system = static_cast<std::uint8_t>(u8(rng));
  m.target_component = static_cast<std::uint8_t>(u8(rng));
  return m;
}

Heartbeat random_heartbeat(std::mt19937& rng) {
  std::uniform_int_distribution<std::uint32_t> u32;
  std::uniform_int_distribution<int> u8(0, 255);
  Heartbeat h;
  h.custom_mode = u32(rng);
  h.type = static_cast<std::uint8_t>(u8(rng));
  h.autopilot = static_cast<std::uint8_t>(u8(rng));
  h.base_mode = static_cast<std::uint8_t>(u8(rng));
  h.system_status = static_cast<std::uint8_t>(u8(rng));
  h.mavlink_version = static_cast<std::uint8_t>(u8(rng));
  return h;
}

bool same(const ManualControl& a, const ManualControl& b) {
  return a.x == b.x && a.y == b.y && a.z == b.z && a.r == b.r && a.buttons == b.buttons && a.target == b.target &&
         a.buttons2 == b.buttons2 && a.enabled_extensions == b.enabled_extensions && a.s == b.s && a.t == b.t &&
         a.aux == b.aux;
}
bool same(const RcChannelsOverride& a, const RcChannelsOverride& b) {
  return a.chan_raw == b.chan_raw && a.target_system == b.target_system && a.target_component == b.target_component;
}
bool same(const Heartbeat& a, const Heartbeat& b) {
  return a.custom_mode == b.custom_mode && a.type == b.type && a.autopilot == b.autopilot && a.base_mode == b.base_mode &&
         a.system_status == b.system_status && a.mavlink_version == b.mavlink_version;
}

TEST(MavlinkRoundTrip, EncodeParseDecodeEveryMessage) {
  std::mt19937 rng(7);
  FrameEncoder enc(255, 190);
  FrameParser parser;
  for (int i = 0; i < 600; ++i) {
    std::vector<Frame> frames;
    if (i % 3 == 0) {
      const auto m = random_manual_control(rng);
      frames = parser.push(enc.encode(m));
      ASSERT_EQ(frames.size(), 1u);
      const auto d = decode<ManualControl>(frames[0]);
      ASSERT_TRUE(d && same(*d, m)) << "i=" << i;
    } else if (i % 3 == 1) {
      const auto m = random_rc(rng);
      frames = parser.push(enc.encode(m));
      ASSERT_EQ(frames.size(), 1u);
      const auto d = decode<RcChannelsOverride>(frames[0]);
      ASSERT_TRUE(d && same(*d, m)) << "i=" << i;
    } else {
      const auto m = random_heartbeat(rng);
      frames = parser.push(enc.encode(m));
      ASSERT_EQ(frames.size(), 1u);
      const auto d = decode<Heartbeat>(frames[0]);
      ASSERT_TRUE(d && same(*d, m)) << "i=" << i;
    }
    EXPECT_EQ(frames[0].sysid, 255);
    EXPECT_EQ(frames[0].compid, 190);
    EXPECT_EQ(frames[0].seq, static_cast<std::uint8_t>(i));
  }
  EXPECT_EQ(parser.stats().frames_ok, 600u);
  EXPECT_EQ(parser.stats().frames_dropped(), 0u);
  EXPECT_EQ(parser.stats().discarded_bytes, 0u);
  EXPECT_EQ(parser.stats().sequence_gaps, 0u);  // the sequence wrapped twice without a gap
}

// ---- the streaming parser ------------------------------------------------------------------

TEST(MavlinkParser, ByteAtATimeEqualsWholeBuffer) {
  std::mt19937 rng(3);
  FrameEncoder enc(1, 1);
  Bytes stream;
  for (int i = 0; i < 50; ++i) {
    const Bytes f = enc.encode(random_manual_control(rng));
    stream.insert(stream.end(), f.begin(), f.end());
  }
  FrameParser a, b;
  const auto whole = a.push(stream);
  std::vector<Frame> bytewise;
  for (std::uint8_t byte : stream) b.push(byte, bytewise);
  ASSERT_EQ(whole.size(), 50u);
  ASSERT_EQ(bytewise.size(), 50u);
  for (std::size_t i = 0; i < whole.size(); ++i) EXPECT_EQ(whole[i].payload, bytewise[i].payload);
}

TEST(MavlinkParser, BadCrcIsRejectedAndTheNextFrameFound) {
  FrameEncoder enc(255, 190);
  ManualControl m;
  m.x = 100;
  Bytes bad = enc.encode(m);
  bad[12] ^= 0x01;  // corrupt one payload bit
  const Bytes good = enc.encode(m);
  Bytes stream = bad;
  stream.insert(stream.end(), good.begin(), good.end());
  FrameParser p;
  const auto frames = p.push(stream);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].seq, 1);
  EXPECT_EQ(p.stats().crc_errors, 1u);
  EXPECT_EQ(p.stats().discarded_bytes, bad.size());
  EXPECT_EQ(p.stats().sequence_gaps, 0u);  // the first sequence number seen was 1
}

TEST(MavlinkParser, SpuriousStartByteDoesNotSwallowTheNextFrame) {
  FrameEncoder enc(255, 190);
  ManualControl m;
  m.x = 42;
  const Bytes good = enc.encode(m);
  // Garbage ending in a fake header announcing a 200-byte payload: a parser that skipped the whole
  // announced length after the checksum failed would lose the good frame that follows.
  Bytes stream = {0x11, 0xFD, 200, 0, 0, 9, 1, 1, 69, 0, 0};  // STX len flags flags seq sys comp id(3)
  stream.insert(stream.end(), good.begin(), good.end());
  Bytes tail(220, 0x55);
  stream.insert(stream.end(), tail.begin(), tail.end());
  FrameParser p;
  const auto frames = p.push(stream);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(decode<ManualControl>(frames[0])->x, 42);
  EXPECT_EQ(p.stats().crc_errors, 1u);
  EXPECT_EQ(p.pending_bytes(), 0u);
}

TEST(MavlinkParser, SignedAndUnknownFramesAreDropped) {
  FrameEncoder enc(255, 190);
  ManualControl m;
  m.x = 1;
  Bytes signed_frame = enc.encode(m);
  signed_frame[2] = kMavlinkIncompatSigned;
  Bytes unknown = {0xFD, 1, 0, 0, 0, 1, 1, 33, 0, 0, 7};
  unknown = with_crc(unknown, 104);
  const Bytes good = enc.encode(m);
  Bytes stream = signed_frame;
  stream.insert(stream.end(), unknown.begin(), unknown.end());
  stream.insert(stream.end(), good.begin(), good.end());
  FrameParser p;
  const auto frames = p.push(stream);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(p.stats().rejected_incompat, 1u);
  EXPECT_EQ(p.stats().unknown_messages, 1u);
  EXPECT_EQ(p.stats().frames_dropped(), 2u);
}

TEST(MavlinkParser, CountsSequenceGapsPerSender) {
  FrameEncoder a(255, 190), b(1, 1);
  FrameParser p;
  Heartbeat hb;
  Bytes stream;
  for (int i = 0; i < 10; ++i) {
    const Bytes fa = a.encode(hb);
    const Bytes fb = b.encode(hb);
    if (i != 3 && i != 4) stream.insert(stream.end(), fa.begin(), fa.end());  // two of a's frames lost
    stream.insert(stream.end(), fb.begin(), fb.end());
  }
  EXPECT_EQ(p.push(stream).size(), 18u);
  EXPECT_EQ(p.stats().sequence_gaps, 2u);
}

// Random streams of frames, bit flips and garbage: the parser finds exactly the frames a brute-force
// search over every offset finds, and accounts for every byte.
TEST(MavlinkParser, MatchesBruteForceOnCorruptedStreams) {
  for (unsigned seed = 1; seed <= 40; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> byte(0, 255), pick(0, 9);
    FrameEncoder enc(255, 190);
    Bytes stream;
    for (int i = 0; i < 60; ++i) {
      Bytes f;
      switch (pick(rng) % 3) {
        case 0: f = enc.encode(random_manual_control(rng)); break;
        case 1: f = enc.encode(random_rc(rng)); break;
        default: f = enc.encode(random_heartbeat(rng)); break;
      }
      const int action = pick(rng);
      if (action == 0) f[static_cast<std::size_t>(byte(rng)) % f.size()] ^= static_cast<std::uint8_t>(1 + byte(rng) % 255);
      if (action == 1) f.resize(f.size() / 2);  // cut short
      stream.insert(stream.end(), f.begin(), f.end());
      if (action >= 7) {
        const int n = byte(rng) % 40;
        for (int k = 0; k < n; ++k) stream.push_back(k % 7 == 0 ? 0xFD : static_cast<std::uint8_t>(byte(rng)));
      }
    }
    stream.insert(stream.end(), 300, 0x00);  // lets every candidate frame complete
    const auto expected = reference::find_frames(stream, extra_of);
    FrameParser p;
    const auto frames = p.push(stream);
    ASSERT_EQ(frames.size(), expected.size()) << "seed " << seed;
    std::size_t frame_bytes = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const Bytes& e = expected[i].bytes;
      EXPECT_EQ(frames[i].seq, e[4]);
      EXPECT_EQ(frames[i].msgid, static_cast<std::uint32_t>(e[7] | (e[8] << 8) | (e[9] << 16)));
      EXPECT_EQ(frames[i].payload, Bytes(e.begin() + 10, e.end() - 2)) << "seed " << seed << " frame " << i;
      frame_bytes += e.size();
    }
    EXPECT_EQ(p.stats().frames_ok, frames.size());
    EXPECT_EQ(p.stats().discarded_bytes + p.pending_bytes() + frame_bytes, stream.size()) << "seed " << seed;
  }
}

}  // namespace
}  // namespace tidewatch::link
