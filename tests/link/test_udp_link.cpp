#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "tidewatch/link/udp.hpp"
#include "tidewatch/link/vehicle_link.hpp"

namespace tidewatch::link {
namespace {

using Bytes = std::vector<std::uint8_t>;

// ---- endpoints -------------------------------------------------------------------------------

TEST(UdpEndpoint, ParsesHostAndPort) {
  const auto e = UdpEndpoint::parse("udp:127.0.0.1:14550");
  EXPECT_EQ(e.host, "127.0.0.1");
  EXPECT_EQ(e.port, 14550);
  EXPECT_EQ(e.to_string(), "udp:127.0.0.1:14550");
  EXPECT_EQ(UdpEndpoint::parse("udp:localhost:1").host, "localhost");
  EXPECT_EQ(UdpEndpoint::parse("udp:127.0.0.1:0", true).port, 0);
}

void expect_error(const std::string& text, const std::string& fragment) {
  try {
    UdpEndpoint::parse(text);
    ADD_FAILURE() << "no error for '" << text << "'";
  } catch (const LinkError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(text), std::string::npos) << what;  // names the offending text
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

TEST(UdpEndpoint, RejectsWithClearMessages) {
  expect_error("tcp:127.0.0.1:14550", "only UDP");
  expect_error("127.0.0.1:14550", "expected udp:HOST:PORT");
  expect_error("udp:127.0.0.1", "port");
  expect_error("udp::14550", "empty host");
  expect_error("udp:127.0.0.1:", "is not a number");
  expect_error("udp:127.0.0.1:14a50", "is not a number");
  expect_error("udp:127.0.0.1:70000", "outside 1..65535");
  expect_error("udp:127.0.0.1:0", "only allowed when listening");
  expect_error("udp:::1:14550", "IPv6");
}

TEST(UdpEndpoint, ResolveFailsWithTheHostName) {
  EXPECT_EQ(resolve(UdpEndpoint::parse("udp:127.0.0.1:5")).ipv4, 0x7F000001u);
  try {
    resolve(UdpEndpoint::parse("udp:no-such-host.invalid:5"));
    ADD_FAILURE() << "resolved an .invalid name";
  } catch (const LinkError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-host.invalid"), std::string::npos);
  }
}

// ---- loopback --------------------------------------------------------------------------------

TEST(UdpSocket, LoopbackSendReceive) {
  UdpSocket server(SocketAddress{0x7F000001u, 0});
  const SocketAddress at = server.local_address();
  ASSERT_EQ(at.ipv4, 0x7F000001u);
  ASSERT_NE(at.port, 0);  // an ephemeral port was assigned
  UdpSocket client(SocketAddress{0x7F000001u, 0});
  const Bytes hello = {1, 2, 3, 0xFD, 0};
  ASSERT_EQ(client.send_to(hello, at), SendStatus::kSent);
  const auto d = server.receive(2.0);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->bytes, hello);
  EXPECT_EQ(d->from, client.local_address());
  // and back to the sender's address
  ASSERT_EQ(server.send_to(Bytes{9}, d->from), SendStatus::kSent);
  const auto back = client.receive(2.0);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->bytes, Bytes{9});
  EXPECT_EQ(client.stats().datagrams_sent, 1u);
  EXPECT_EQ(server.stats().datagrams_received, 1u);
}

TEST(UdpSocket, ReceiveTimesOut) {
  UdpSocket s(SocketAddress{0x7F000001u, 0});
  EXPECT_FALSE(s.receive(0.0).has_value());  // nothing queued: returns at once
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(s.receive(0.05).has_value());
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(waited, 0.04);  // it did wait (the upper bound is not checked: the machine is shared)
}

TEST(UdpSocket, BindingABusyPortNamesTheAddress) {
  UdpSocket a(SocketAddress{0x7F000001u, 0});
  try {
    UdpSocket b(a.local_address());
    ADD_FAILURE() << "bound the same port twice";
  } catch (const LinkError& e) {
    EXPECT_NE(std::string(e.what()).find(a.local_address().to_string()), std::string::npos) << e.what();
  }
}

// ---- vehicle link with a recording transport -------------------------------------------------

class Recorder : public DatagramTransport {
 public:
  explicit Recorder(std::vector<Bytes>* sink, SendStatus status = SendStatus::kSent) : sink_(sink), status_(status) {}
  SendStatus send(const Bytes& d) override {
    sink_->push_back(d);
    return status_;
  }

 private:
  std::vector<Bytes>* sink_;
  SendStatus status_;
};

std::vector<Frame> parse_all(const std::vector<Bytes>& datagrams, FrameParser& p) {
  std::vector<Frame> out;
  for (const Bytes& d : datagrams) {
    auto f = p.push(d);
    EXPECT_EQ(f.size(), 1u) << "one frame per datagram";
    out.insert(out.end(), f.begin(), f.end());
  }
  return out;
}

TEST(VehicleLink, HeartbeatAtOneHertzAndOneCommandPerFrame) {
  std::vector<Bytes> sent;
  VehicleLink link(VehicleLinkOptions{}, std::make_unique<Recorder>(&sent));
  const double fps = 30.0;
  const int frames = 300;  // 10 s
  for (int i = 0; i < frames; ++i) link.send_setpoints(100.0 + i / fps, {0.5, -0.25, 0.1});
  FrameParser p;
  const auto all = parse_all(sent, p);
  int heartbeats = 0, commands = 0;
  std::vector<double> heartbeat_times;
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].sysid, 255);
    EXPECT_EQ(all[i].compid, 190);
    EXPECT_EQ(all[i].seq, static_cast<std::uint8_t>(i));
    if (auto hb = decode<Heartbeat>(all[i])) {
      ++heartbeats;
      EXPECT_EQ(hb->type, kMavTypeGcs);
      EXPECT_EQ(hb->autopilot, kMavAutopilotInvalid);
      EXPECT_EQ(hb->mavlink_version, 3);
    }
    if (auto mc = decode<ManualControl>(all[i])) {
      ++commands;
      EXPECT_EQ(mc->x, 500);
      EXPECT_EQ(mc->r, -250);
      EXPECT_EQ(mc->z, 550);
      EXPECT_EQ(mc->target, 1);
    }
  }
  EXPECT_EQ(commands, frames);
  EXPECT_EQ(heartbeats, 10);  // t = 100, 101, ..., 109
  EXPECT_EQ(link.stats().heartbeats_sent, 10u);
  EXPECT_EQ(link.stats().manual_control_sent, static_cast<std::uint64_t>(frames));
  EXPECT_EQ(link.stats().rc_override_sent, 0u);
}

TEST(VehicleLink, UntrustedCommandsAreNeutral) {
  std::vector<Bytes> sent;
  VehicleLinkOptions o;
  o.rc_override = true;
  VehicleLink link(o, std::make_unique<Recorder>(&sent));
  const Setpoints u{0.9, 0.9, 0.9};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(link.send_setpoints(0.0, u).neutral);
  for (CommandTrust t : {CommandTrust::kNoFrame, CommandTrust::kPipelineFailure, CommandTrust::kNoEscape}) {
    const LinkCommand c = link.send_setpoints(0.1, u, t);
    EXPECT_TRUE(c.neutral) << to_string(t);
    EXPECT_EQ(c.manual_control.x, 0);
    EXPECT_EQ(c.manual_control.z, 500);
    EXPECT_EQ(c.manual_control.r, 0);
  }
  const LinkCommand bad = link.send_setpoints(0.2, {nan, 0.1, 0.1});
  EXPECT_TRUE(bad.neutral);
  EXPECT_EQ(bad.trust, CommandTrust::kPipelineFailure);
  ControlOutput failed;  // EscapeSource::kNeutral
  failed.setpoints = u;
  EXPECT_TRUE(link.send_control(0.3, failed).neutral);
  ControlOutput upward;
  upward.source = EscapeSource::kUpwardFallback;
  upward.setpoints = {0.0, 0.0, 0.6};
  const LinkCommand up = link.send_control(0.4, upward);
  EXPECT_FALSE(up.neutral);
  EXPECT_EQ(up.manual_control.z, 800);
  EXPECT_TRUE(link.send_neutral(0.5, CommandTrust::kTrusted).neutral);
  EXPECT_EQ(link.stats().neutral_commands, 6u);

  // The RC override copies follow the MANUAL_CONTROL they accompany.
  FrameParser p;
  std::vector<RcChannelsOverride> rcs;
  for (const Frame& f : parse_all(sent, p)) {
    if (auto rc = decode<RcChannelsOverride>(f)) rcs.push_back(*rc);
  }
  ASSERT_EQ(rcs.size(), 8u);
  EXPECT_EQ(rcs[0].chan_raw[4], 1860);  // 1500 + 400 * 0.9
  for (std::size_t i = 1; i <= 5; ++i) EXPECT_EQ(rcs[i].chan_raw[4], 1500);
  EXPECT_EQ(rcs[6].chan_raw[2], 1740);  // upward: throttle 1500 + 400 * 0.6
}

// The end of a run: the last commands on the link are neutral copies, and nothing follows them.
TEST(VehicleLink, StopNeutralIsTheLastCommand) {
  for (bool rc : {false, true}) {
    std::vector<Bytes> sent;
    VehicleLinkOptions o;
    o.rc_override = rc;
    VehicleLink link(o, std::make_unique<Recorder>(&sent));
    link.send_setpoints(0.0, {0.9, 0.5, 0.5});  // a climb at full ahead is in force
    const LinkCommand last = link.stop_neutral(0.05);
    EXPECT_TRUE(last.sent);
    EXPECT_TRUE(last.neutral);
    EXPECT_TRUE(link.stopped());
    const std::size_t at_stop = sent.size();
    // After the stop nothing is sent, whatever is asked and however much time passes.
    EXPECT_FALSE(link.send_setpoints(0.1, {1.0, 0.0, 0.0}).sent);
    ControlOutput go;
    go.setpoints = {1.0, 0.0, 0.0};
    go.source = EscapeSource::kRoi;
    EXPECT_FALSE(link.send_control(2.0, go).sent);
    EXPECT_FALSE(link.send_neutral(3.0, CommandTrust::kNoFrame).sent);
    link.tick(5.0);
    EXPECT_FALSE(link.stop_neutral(6.0).sent);
    EXPECT_EQ(sent.size(), at_stop);
    EXPECT_EQ(link.stats().commands_after_stop, 4u);

    FrameParser p;
    std::vector<ManualControl> mcs;
    std::vector<RcChannelsOverride> rcs;
    for (const Frame& f : parse_all(sent, p)) {
      if (auto mc = decode<ManualControl>(f)) mcs.push_back(*mc);
      if (auto r = decode<RcChannelsOverride>(f)) rcs.push_back(*r);
    }
    ASSERT_EQ(mcs.size(), 1u + 3u);  // the climb, then three neutral copies
    EXPECT_EQ(mcs[0].x, 900);
    for (std::size_t i = 1; i < mcs.size(); ++i) {
      EXPECT_EQ(mcs[i].x, 0);
      EXPECT_EQ(mcs[i].y, 0);
      EXPECT_EQ(mcs[i].z, 500);
      EXPECT_EQ(mcs[i].r, 0);
    }
    ASSERT_EQ(rcs.size(), rc ? 4u : 0u);
    for (std::size_t i = 1; i < rcs.size(); ++i) {
      for (int ch = 0; ch < 6; ++ch) EXPECT_EQ(rcs[i].chan_raw[static_cast<std::size_t>(ch)], 1500) << "channel " << ch + 1;
    }
  }
  VehicleLinkOptions bad;
  bad.final_neutral_copies = 0;
  std::vector<Bytes> sink;
  EXPECT_THROW(VehicleLink(bad, std::make_unique<Recorder>(&sink)), std::invalid_argument);
}

TEST(VehicleLink, FullSocketDropsAndCounts) {
  std::vector<Bytes> sent;
  VehicleLink link(VehicleLinkOptions{}, std::make_unique<Recorder>(&sent, SendStatus::kWouldBlock));
  for (int i = 0; i < 5; ++i) {
    const LinkCommand c = link.send_setpoints(i * 0.1, {0.1, 0, 0});
    EXPECT_EQ(c.status, SendStatus::kWouldBlock);
  }
  EXPECT_EQ(link.stats().dropped_would_block, 6u);  // 5 commands + 1 heartbeat
  EXPECT_EQ(link.stats().send_errors, 0u);
}

TEST(VehicleLink, ConfigurableIdsAndValidation) {
  std::vector<Bytes> sent;
  VehicleLinkOptions o;
  o.system_id = 42;
  o.component_id = 191;
  o.target_system = 7;
  VehicleLink link(o, std::make_unique<Recorder>(&sent));
  link.send_setpoints(0.0, {0, 0, 0});
  FrameParser p;
  const auto all = parse_all(sent, p);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].sysid, 42);
  EXPECT_EQ(all[1].compid, 191);
  EXPECT_EQ(decode<ManualControl>(all[1])->target, 7);
  o.system_id = 0;
  EXPECT_THROW(VehicleLink(o, std::make_unique<Recorder>(&sent)), std::invalid_argument);
  o.system_id = 255;
  o.heartbeat_period_s = 0.0;
  EXPECT_THROW(VehicleLink(o, std::make_unique<Recorder>(&sent)), std::invalid_argument);
  ParamList list;
  o.describe(list);
  EXPECT_NE(list.find("heartbeat_period_s"), nullptr);
  EXPECT_NE(list.find("rc_override"), nullptr);
}

TEST(VehicleLink, OverLoopbackUdp) {
  UdpSocket vehicle(SocketAddress{0x7F000001u, 0});
  VehicleLink link = VehicleLink::open_udp("udp:127.0.0.1:" + std::to_string(vehicle.local_address().port));
  link.send_setpoints(0.0, {1.0, 0.0, -1.0});
  FrameParser p;
  std::vector<Frame> frames;
  for (int i = 0; i < 2; ++i) {
    const auto d = vehicle.receive(2.0);
    ASSERT_TRUE(d.has_value());
    const auto f = p.push(d->bytes);
    frames.insert(frames.end(), f.begin(), f.end());
  }
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_TRUE(decode<Heartbeat>(frames[0]).has_value());
  const auto mc = decode<ManualControl>(frames[1]);
  ASSERT_TRUE(mc.has_value());
  EXPECT_EQ(mc->x, 1000);
  EXPECT_EQ(mc->z, 0);

  // The vehicle answers with its own HEARTBEAT to the address the commands came from.
  const auto from = vehicle.receive(0.0);  // nothing more queued
  EXPECT_FALSE(from.has_value());
  Heartbeat vh;
  vh.type = kMavTypeSubmarine;
  vh.autopilot = kMavAutopilotArdupilotmega;
  FrameEncoder venc(1, 1);
  // Reply to the link's socket: its address is the source of the datagrams just received.
  link.send_setpoints(0.1, {0, 0, 0});
  const auto d = vehicle.receive(2.0);
  ASSERT_TRUE(d.has_value());
  ASSERT_EQ(vehicle.send_to(venc.encode(vh), d->from), SendStatus::kSent);
  for (int i = 0; i < 200 && !link.vehicle_heartbeat(); ++i) {
    link.poll();
    if (!link.vehicle_heartbeat()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(link.vehicle_heartbeat().has_value());
  EXPECT_EQ(link.vehicle_heartbeat()->type, kMavTypeSubmarine);
  EXPECT_EQ(link.stats().vehicle_heartbeats, 1u);
}

}  // namespace
}  // namespace tidewatch::link
