#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <random>

#include "tidewatch/link/frame_transport.hpp"
#include "tidewatch/link/sim_vehicle_source.hpp"

namespace tidewatch::link {
namespace {

UdpEndpoint tcp_at(std::uint16_t port) { return parse_endpoint("tcp:127.0.0.1:" + std::to_string(port), "tcp", true); }

TEST(FrameTransport, FramesArriveWholeAndInOrder) {
  FrameServer server(tcp_at(0));
  const std::uint16_t port = server.local_address().port;
  ASSERT_NE(port, 0);
  EXPECT_FALSE(server.send(FrameMessage{0, 0.0, cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3))}, 0.1));  // no client
  FrameClient client(tcp_at(port), 5.0);
  ASSERT_TRUE(server.wait_for_client(5.0));
  std::mt19937 rng(5);
  std::vector<FrameMessage> sent;
  for (std::uint32_t i = 0; i < 12; ++i) {
    FrameMessage f;
    f.index = i;
    f.time_s = 0.1 * i + 1e-9;
    const int w = 16 + 37 * static_cast<int>(i), h = 9 + 5 * static_cast<int>(i);
    f.image.create(h, w, i % 4 == 3 ? CV_8UC1 : CV_8UC3);
    cv::randu(f.image, 0, 256);
    sent.push_back(f);
  }
  // A non-continuous view (a region of a larger image) is sent as its pixels.
  cv::Mat big(100, 100, CV_8UC3);
  cv::randu(big, 0, 256);
  sent.push_back(FrameMessage{99, 9.9, big(cv::Rect(10, 20, 30, 40))});
  for (const auto& f : sent) ASSERT_TRUE(server.send(f, 5.0));
  for (const auto& f : sent) {
    const auto got = client.receive(5.0);
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(got->index, f.index);
    EXPECT_EQ(got->time_s, f.time_s);
    ASSERT_EQ(got->image.size(), f.image.size());
    ASSERT_EQ(got->image.type(), f.image.type());
    EXPECT_EQ(cv::norm(got->image, f.image, cv::NORM_INF), 0.0);
  }
  EXPECT_FALSE(client.receive(0.02).has_value());  // nothing more: times out
  EXPECT_EQ(server.stats().frames_sent, sent.size());
  EXPECT_EQ(server.stats().frames_dropped, 1u);
}

cv::Mat big_frame(int value) { return cv::Mat(360, 640, CV_8UC3, cv::Scalar(value, value, value)); }

// A controller that stops reading (stopped, frozen) is kept: the frame it did not take stays queued and
// whole, frames rendered meanwhile are skipped, and when it reads again every frame it gets is intact.
TEST(FrameTransport, AStalledClientIsKeptAndItsFramesStayWhole) {
  FrameServer server(tcp_at(0));
  FrameClient client(tcp_at(server.local_address().port), 5.0);
  ASSERT_TRUE(server.wait_for_client(5.0));
  std::uint32_t k = 0;
  int stalled_at = -1;
  for (; k < 200; ++k) {
    if (!server.send(FrameMessage{k, 0.1 * k, big_frame(static_cast<int>(k % 256))}, 0.02)) {
      stalled_at = static_cast<int>(k);
      break;
    }
  }
  ASSERT_GE(stalled_at, 0) << "the socket buffers took 200 frames of 691 kB";
  EXPECT_GT(server.queued_bytes(), 0u);
  for (std::uint32_t i = 1; i <= 5; ++i) EXPECT_FALSE(server.send(FrameMessage{k + i, 0.0, big_frame(1)}, 0.0));
  EXPECT_TRUE(server.has_client());
  EXPECT_EQ(server.stats().stalls, 1u);
  EXPECT_EQ(server.stats().frames_dropped, 5u);
  EXPECT_EQ(server.stats().disconnects, 0u);
  // The client reads again: frames 0 .. stalled_at arrive whole and in order, then the next frame sent.
  std::uint32_t expect = 0;
  bool resumed = false;
  for (int tries = 0; tries < 1000 && expect <= static_cast<std::uint32_t>(stalled_at); ++tries) {
    auto f = client.receive(0.01);
    if (!f) {
      if (!resumed) resumed = server.send(FrameMessage{500, 50.0, big_frame(200)}, 0.01);
      continue;
    }
    ASSERT_EQ(f->index, expect);
    ASSERT_EQ(f->image.size(), cv::Size(640, 360));
    EXPECT_EQ(cv::norm(f->image, big_frame(static_cast<int>(expect % 256)), cv::NORM_INF), 0.0) << expect;
    ++expect;
  }
  EXPECT_EQ(expect, static_cast<std::uint32_t>(stalled_at) + 1);
  for (int tries = 0; tries < 100 && !resumed; ++tries) resumed = server.send(FrameMessage{500, 50.0, big_frame(200)}, 0.05);
  ASSERT_TRUE(resumed);
  auto next = client.receive(5.0);
  ASSERT_TRUE(next.has_value());
  EXPECT_EQ(next->index, 500u);
  EXPECT_EQ(cv::norm(next->image, big_frame(200), cv::NORM_INF), 0.0);
}

// A controller that closed (or died) is dropped, and a new one can connect and get frames.
TEST(FrameTransport, AClosedClientIsDroppedAndANewOneCanConnect) {
  FrameServer server(tcp_at(0));
  const std::uint16_t port = server.local_address().port;
  {
    FrameClient first(tcp_at(port), 5.0);
    ASSERT_TRUE(server.wait_for_client(5.0));
    ASSERT_TRUE(server.send(FrameMessage{0, 0.0, big_frame(3)}, 1.0));
    ASSERT_TRUE(first.receive(5.0).has_value());
  }
  // The first sends after the close may still be taken by the kernel; a reset follows.
  bool dropped = false;
  for (std::uint32_t k = 1; k < 50 && !dropped; ++k) dropped = !server.send(FrameMessage{k, 0.0, big_frame(4)}, 0.2);
  ASSERT_TRUE(dropped);
  EXPECT_FALSE(server.has_client());
  EXPECT_EQ(server.stats().disconnects, 1u);
  FrameClient second(tcp_at(port), 5.0);
  ASSERT_TRUE(server.wait_for_client(5.0));
  ASSERT_TRUE(server.send(FrameMessage{77, 7.7, big_frame(9)}, 1.0));
  auto f = second.receive(5.0);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->index, 77u);
  EXPECT_EQ(server.stats().clients_accepted, 2u);
}

TEST(FrameTransport, HeaderLayout) {
  FrameMessage f{7, 0.5, cv::Mat(2, 3, CV_8UC3)};
  const auto h = frame_header(f);
  ASSERT_EQ(h.size(), kFrameHeaderBytes);
  EXPECT_EQ(std::string(h.begin(), h.begin() + 4), "TWF1");
  EXPECT_EQ(h[4], 7);
  EXPECT_EQ(h[15], 0x3F);  // 0.5 = 0x3FE0000000000000, little-endian: byte 15 is the top byte
  EXPECT_EQ(h[14], 0xE0);
  EXPECT_EQ(h[16], 3);     // width
  EXPECT_EQ(h[20], 2);     // height
  EXPECT_EQ(h[24], 3);     // channels
  EXPECT_EQ(h[28], 18);    // payload bytes
  EXPECT_THROW(frame_header(FrameMessage{0, 0, cv::Mat(2, 2, CV_32F)}), std::invalid_argument);
}

TEST(FrameTransport, ClientRejectsAForeignStreamAndAClosedServer) {
  // A server that speaks something else.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(0x7F000001u);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  socklen_t len = sizeof(a);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  {
    FrameClient client(tcp_at(ntohs(a.sin_port)), 5.0);
    const int peer = ::accept(fd, nullptr, nullptr);
    const std::string junk = "HTTP/1.1 200 OK\r\nContent-Length: 100\r\n\r\n";
    ASSERT_EQ(::send(peer, junk.data(), junk.size(), 0), static_cast<ssize_t>(junk.size()));
    EXPECT_THROW(client.receive(5.0), LinkError);
    ::close(peer);
  }
  {
    FrameClient client(tcp_at(ntohs(a.sin_port)), 5.0);
    ::close(::accept(fd, nullptr, nullptr));
    EXPECT_THROW(client.receive(5.0), LinkError);
  }
  ::close(fd);
  // Nobody listening: a clear error after the timeout.
  try {
    FrameClient nobody(tcp_at(ntohs(a.sin_port)), 0.2);
    ADD_FAILURE() << "connected to a closed port";
  } catch (const LinkError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot connect to frames at tcp:127.0.0.1:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tidewatch::link

namespace tidewatch::link {
namespace {

TEST(SimVehicleFrameSource, ReadsFramesUntilTheSimulatorCloses) {
  auto server = std::make_unique<FrameServer>(tcp_at(0));
  const std::string spec = "tcp:127.0.0.1:" + std::to_string(server->local_address().port);
  EXPECT_TRUE(is_sim_vehicle_spec(spec));
  EXPECT_FALSE(is_sim_vehicle_spec("udp:127.0.0.1:5"));
  SimVehicleFrameSource source(spec, 5.0, 5.0);
  ASSERT_TRUE(server->wait_for_client(5.0));
  ASSERT_TRUE(server->send(FrameMessage{0, 0.0, cv::Mat(6, 8, CV_8UC3, cv::Scalar(10, 20, 30))}, 5.0));
  ASSERT_TRUE(server->send(FrameMessage{1, 0.1, cv::Mat(6, 8, CV_8UC1, cv::Scalar(77))}, 5.0));
  io::Frame f;
  ASSERT_TRUE(source.read(f));
  EXPECT_EQ(f.index, 0);
  EXPECT_EQ(f.bgr.at<cv::Vec3b>(2, 3), cv::Vec3b(10, 20, 30));
  ASSERT_TRUE(source.read(f));
  EXPECT_EQ(f.index, 1);
  EXPECT_DOUBLE_EQ(f.time_s, 0.1);
  EXPECT_EQ(f.bgr.type(), CV_8UC3);
  EXPECT_EQ(f.bgr.at<cv::Vec3b>(5, 7), cv::Vec3b(77, 77, 77));
  server.reset();  // the simulator ends the run
  EXPECT_FALSE(source.read(f));
  EXPECT_NE(source.end_reason().find("closed"), std::string::npos) << source.end_reason();
  EXPECT_EQ(source.name(), spec);
}

TEST(SimVehicleFrameSource, NobodyServingIsAnInputError) {
  std::uint16_t port = 0;
  {
    FrameServer s(tcp_at(0));
    port = s.local_address().port;
  }
  try {
    SimVehicleFrameSource source("tcp:127.0.0.1:" + std::to_string(port), 0.2);
    ADD_FAILURE() << "connected to a closed port";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sim vehicle"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SimVehicleFrameSource("tcp:nohost", 0.1), io::InputError);
}

}  // namespace
}  // namespace tidewatch::link
