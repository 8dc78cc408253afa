// One MAVLink parser per sender (SenderParsers) and the vehicle's end of the link (VehiclePort): a sender's
// garbage never delays another sender's frames, the table stays bounded without pushing out a verified
// controller, and replies go only to senders that spoke valid MAVLink.
#include <gtest/gtest.h>

#include <vector>

#include "tidewatch/link/mavlink.hpp"
#include "tidewatch/link/sender_parsers.hpp"
#include "tidewatch/link/vehicle_port.hpp"

namespace tidewatch::link {
namespace {

using Bytes = std::vector<std::uint8_t>;

SocketAddress at(std::uint16_t port) { return SocketAddress{0x7F000001u, port}; }

/// A 10-byte header-only datagram claiming a 255-byte payload of a known message: a parser that
/// takes it as a frame start waits for 257 more bytes before it can reject it.
Bytes header_only(std::uint8_t seq) { return Bytes{0xFD, 0xFF, 0x00, 0x00, seq, 0x01, 0x01, 69, 0x00, 0x00}; }

Bytes manual_control(FrameEncoder& enc, std::int16_t x) {
  ManualControl m;
  m.x = x;
  m.z = 500;
  m.target = 1;
  return enc.encode(m);
}

TEST(SenderParsers, AFloodFromOneSenderNeverDelaysAnother) {
  SenderParsers parsers(4);
  FrameEncoder controller(255, 190);
  const SocketAddress flood = at(4000), pilot = at(5000);
  for (int k = 0; k < 500; ++k) {
    for (int i = 0; i < 7; ++i) EXPECT_TRUE(parsers.push(flood, header_only(static_cast<std::uint8_t>(i))).empty());
    // The controller's frame comes out of the datagram that carries it.
    const auto frames = parsers.push(pilot, manual_control(controller, static_cast<std::int16_t>(k)));
    ASSERT_EQ(frames.size(), 1u) << "datagram " << k;
    EXPECT_EQ(decode<ManualControl>(frames[0])->x, k);
  }
  EXPECT_TRUE(parsers.verified(pilot));
  EXPECT_FALSE(parsers.verified(flood));
  const auto s = parsers.stats();
  EXPECT_EQ(s.parser.frames_ok, 500u);
  EXPECT_EQ(s.datagrams, 500u * 8u);
  EXPECT_EQ(s.parser.sequence_gaps, 0u);
}

// The same stream through one shared parser: the reason for the table. The controller's frames are held
// inside the bogus 267-byte frames and come out late, many datagrams after they arrived.
TEST(SenderParsers, OneSharedParserIsDelayedByTheSameFlood) {
  FrameParser shared;
  FrameEncoder controller(255, 190);
  int on_time = 0, total = 0;
  for (int k = 0; k < 500; ++k) {
    for (int i = 0; i < 7; ++i) total += static_cast<int>(shared.push(header_only(static_cast<std::uint8_t>(i))).size());
    const auto frames = shared.push(manual_control(controller, static_cast<std::int16_t>(k)));
    total += static_cast<int>(frames.size());
    for (const auto& f : frames) on_time += decode<ManualControl>(f)->x == k;
  }
  EXPECT_LT(on_time, 50) << "the shared parser is not delayed by a header-only flood any more";
}

TEST(SenderParsers, AFrameSplitOverDatagramsOfOneSenderIsAssembled) {
  SenderParsers parsers;
  FrameEncoder a(10, 1), b(20, 1);
  const Bytes fa = manual_control(a, 111), fb = manual_control(b, 222);
  const Bytes fa1(fa.begin(), fa.begin() + 7), fa2(fa.begin() + 7, fa.end());
  EXPECT_TRUE(parsers.push(at(1), fa1).empty());
  EXPECT_TRUE(parsers.push(at(2), header_only(0)).empty());  // another sender in between
  const auto gb = parsers.push(at(3), fb);
  ASSERT_EQ(gb.size(), 1u);
  EXPECT_EQ(gb[0].sysid, 20);
  const auto ga = parsers.push(at(1), fa2);
  ASSERT_EQ(ga.size(), 1u);
  EXPECT_EQ(decode<ManualControl>(ga[0])->x, 111);
}

TEST(SenderParsers, BoundedAndAVerifiedSenderOutlivesAFloodFromManyAddresses) {
  SenderParsers parsers(4);
  FrameEncoder controller(255, 190);
  const SocketAddress pilot = at(5000);
  ASSERT_EQ(parsers.push(pilot, manual_control(controller, 1)).size(), 1u);
  for (std::uint16_t port = 6000; port < 6100; ++port) {
    parsers.push(at(port), header_only(0));
    EXPECT_LE(parsers.size(), 4u);
    EXPECT_TRUE(parsers.verified(pilot)) << "evicted by the flood at port " << port;
  }
  const auto s = parsers.stats();
  EXPECT_EQ(s.senders_seen, 101u);
  EXPECT_EQ(s.evictions, 97u);
  EXPECT_EQ(s.evicted_verified, 0u);
  // Each evicted partial frame (10 bytes) counts as discarded.
  EXPECT_EQ(s.parser.discarded_bytes, 97u * 10u);
  ASSERT_EQ(parsers.push(pilot, manual_control(controller, 2)).size(), 1u);
}

TEST(SenderParsers, WhenEverySenderIsVerifiedTheLeastRecentlyHeardGoes) {
  SenderParsers parsers(3);
  std::vector<FrameEncoder> enc;
  for (int i = 0; i < 4; ++i) enc.emplace_back(static_cast<std::uint8_t>(i + 1), 1);
  for (std::uint16_t i = 0; i < 3; ++i) parsers.push(at(i), manual_control(enc[i], 0));
  parsers.push(at(0), manual_control(enc[0], 0));  // 1 is now the least recently heard
  parsers.push(at(3), manual_control(enc[3], 0));
  EXPECT_TRUE(parsers.verified(at(0)));
  EXPECT_FALSE(parsers.verified(at(1)));
  EXPECT_TRUE(parsers.verified(at(2)));
  EXPECT_TRUE(parsers.verified(at(3)));
  EXPECT_EQ(parsers.stats().evicted_verified, 1u);
  const auto v = parsers.verified_senders();
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0], at(3));  // most recently heard first
  EXPECT_EQ(v[1], at(0));
  EXPECT_EQ(v[2], at(2));
}

TEST(SenderParsers, ZeroSendersIsRejected) { EXPECT_THROW(SenderParsers(0), std::invalid_argument); }

// ---- the vehicle's port over loopback --------------------------------------------------------

std::vector<Frame> frames_at(UdpSocket& s, FrameParser& parser, double timeout_s) {
  std::vector<Frame> out;
  while (auto d = s.receive(timeout_s)) {
    for (auto& f : parser.push(d->bytes)) out.push_back(f);
    timeout_s = 0.05;
  }
  return out;
}

TEST(VehiclePort, RepliesOnlyToSendersThatSpokeValidMavlink) {
  VehiclePort port(at(0), 1, kMavCompIdAutopilot1);
  const SocketAddress to = port.local_address();
  UdpSocket garbage(at(0)), pilot(at(0));
  Heartbeat vehicle_hb;
  vehicle_hb.type = kMavTypeSubmarine;
  // Nobody has spoken MAVLink yet.
  EXPECT_EQ(port.send_to_verified(vehicle_hb), 0u);
  ASSERT_EQ(garbage.send_to(header_only(0), to), SendStatus::kSent);
  ASSERT_EQ(garbage.send_to(Bytes{1, 2, 3, 0xFD}, to), SendStatus::kSent);
  for (int i = 0; i < 2; ++i) {
    auto got = port.receive(1.0);
    ASSERT_TRUE(got.has_value());
    EXPECT_TRUE(got->empty());
  }
  EXPECT_EQ(port.send_to_verified(vehicle_hb), 0u) << "garbage made its sender a reply target";
  FrameEncoder gcs(255, 190);
  ASSERT_EQ(pilot.send_to(manual_control(gcs, 300), to), SendStatus::kSent);
  ASSERT_EQ(garbage.send_to(header_only(1), to), SendStatus::kSent);  // the last datagram is garbage again
  auto got = port.receive(1.0);
  ASSERT_TRUE(got.has_value());
  ASSERT_EQ(got->size(), 1u);
  EXPECT_EQ(decode<ManualControl>(got->front())->x, 300);
  ASSERT_TRUE(port.receive(1.0).has_value());
  EXPECT_EQ(port.send_to_verified(vehicle_hb), 1u);
  FrameParser at_pilot, at_garbage;
  const auto heard = frames_at(pilot, at_pilot, 1.0);
  ASSERT_EQ(heard.size(), 1u);
  EXPECT_EQ(decode<Heartbeat>(heard[0])->type, kMavTypeSubmarine);
  EXPECT_EQ(heard[0].sysid, 1);
  EXPECT_TRUE(frames_at(garbage, at_garbage, 0.1).empty()) << "the garbage sender heard the vehicle";
  EXPECT_EQ(port.stats().replies_sent, 1u);
}

TEST(VehiclePort, BadOptionsAreAConfigError) {
  VehiclePortOptions o;
  o.max_senders = 0;
  EXPECT_THROW(VehiclePort(at(0), 1, 1, o), ConfigError);
}

}  // namespace
}  // namespace tidewatch::link
