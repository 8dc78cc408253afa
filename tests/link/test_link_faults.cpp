// The link-fault model and the UDP fault proxy of tests/support/link_faults.hpp: each fault happens at its
// set rate (measured here from what comes out, independently of the model's own counters), seeds repeat.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "support/link_faults.hpp"
#include "tidewatch/link/udp.hpp"

namespace tidewatch::testing {
namespace {

using Bytes = std::vector<std::uint8_t>;
constexpr double kForever = std::numeric_limits<double>::infinity();

Bytes numbered(std::uint32_t id) {
  Bytes b(16, 0xA5);
  for (int i = 0; i < 4; ++i) b[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(id >> (8 * i));
  return b;
}
std::uint32_t id_of(const Bytes& b) {
  std::uint32_t id = 0;
  for (int i = 0; i < 4; ++i) id |= static_cast<std::uint32_t>(b[static_cast<std::size_t>(i)]) << (8 * i);
  return id;
}

/// What came out of the model for n numbered datagrams pushed 1 ms apart, popped as they fall due.
struct Released {
  std::vector<Bytes> out;
  std::vector<double> latency_s;  ///< release time - push time of each output, when the id is intact
};
Released push_numbered(LinkFaults& faults, std::uint32_t n) {
  Released r;
  std::vector<double> pushed(n);
  auto collect = [&](double now) {
    for (auto& b : faults.pop_due(now)) {
      const std::uint32_t id = id_of(b);
      r.latency_s.push_back(id < n ? now - pushed[id] : -1.0);
      r.out.push_back(std::move(b));
    }
  };
  for (std::uint32_t i = 0; i < n; ++i) {
    const double now = 1e-3 * i;
    pushed[i] = now;
    faults.push(numbered(i), now);
    collect(now);
  }
  collect(kForever);
  return r;
}

/// The measured rate, in the test's XML report (--gtest_output=xml) beside what it was set to.
void record_rate(const std::string& name, double measured) {
  ::testing::Test::RecordProperty(name, std::to_string(measured));
}

/// Binomial tolerance: 4.5 standard deviations of a fraction over n trials.
double tolerance(double p, double n) { return 4.5 * std::sqrt(p * (1.0 - p) / n); }

/// Datagrams that some later-numbered datagram overtook.
double overtaken_fraction(const std::vector<Bytes>& out, std::uint32_t n) {
  std::vector<std::size_t> pos(n, std::numeric_limits<std::size_t>::max());
  for (std::size_t i = 0; i < out.size(); ++i) pos[id_of(out[i])] = std::min(pos[id_of(out[i])], i);
  std::size_t later_min = std::numeric_limits<std::size_t>::max(), overtaken = 0;
  for (std::uint32_t id = n; id-- > 0;) {
    if (pos[id] > later_min) ++overtaken;
    later_min = std::min(later_min, pos[id]);
  }
  return static_cast<double>(overtaken) / n;
}

constexpr std::uint32_t kN = 40000;

TEST(LinkFaults, LossAtItsRate) {
  for (double p : {0.05, 0.2, 0.5}) {
    LinkFaultRates rates;
    rates.loss = p;
    rates.seed = 11;
    LinkFaults faults(rates);
    const Released r = push_numbered(faults, kN);
    const double delivered = static_cast<double>(r.out.size()) / kN;
    EXPECT_NEAR(1.0 - delivered, p, tolerance(p, kN)) << "loss " << p;
    record_rate("loss_" + std::to_string(p), 1.0 - delivered);
    for (std::size_t i = 1; i < r.out.size(); ++i) ASSERT_LT(id_of(r.out[i - 1]), id_of(r.out[i])) << "loss alone reordered";
    EXPECT_EQ(faults.counts().lost + faults.counts().out, kN);
  }
}

TEST(LinkFaults, DuplicationAtItsRate) {
  LinkFaultRates rates;
  rates.duplicate = 0.2;
  LinkFaults faults(rates);
  const Released r = push_numbered(faults, kN);
  std::map<std::uint32_t, int> copies;
  for (const auto& b : r.out) ++copies[id_of(b)];
  int twice = 0;
  for (const auto& [id, c] : copies) {
    ASSERT_LE(c, 2) << id;
    twice += c == 2;
  }
  EXPECT_EQ(copies.size(), kN);
  EXPECT_NEAR(static_cast<double>(twice) / kN, 0.2, tolerance(0.2, kN));
  record_rate("duplicate_0.2", static_cast<double>(twice) / kN);
}

TEST(LinkFaults, CorruptionFlipsOneBitAtItsRate) {
  LinkFaultRates rates;
  rates.corrupt = 0.2;
  rates.seed = 5;
  LinkFaults faults(rates);
  const Released r = push_numbered(faults, kN);
  ASSERT_EQ(r.out.size(), kN);  // nothing lost or reordered: compare by position
  int corrupted = 0;
  for (std::uint32_t i = 0; i < kN; ++i) {
    const Bytes want = numbered(i);
    ASSERT_EQ(r.out[i].size(), want.size());
    int bits = 0;
    for (std::size_t k = 0; k < want.size(); ++k) bits += __builtin_popcount(static_cast<unsigned>(want[k] ^ r.out[i][k]));
    ASSERT_LE(bits, 1) << "datagram " << i;
    corrupted += bits;
  }
  EXPECT_NEAR(static_cast<double>(corrupted) / kN, 0.2, tolerance(0.2, kN));
  record_rate("corrupt_0.2", static_cast<double>(corrupted) / kN);
}

TEST(LinkFaults, ReorderingHoldsADatagramBehindTheNext) {
  LinkFaultRates rates;
  rates.reorder = 0.2;
  rates.seed = 3;
  LinkFaults faults(rates);
  const Released r = push_numbered(faults, kN);
  ASSERT_EQ(r.out.size(), kN);
  EXPECT_NEAR(overtaken_fraction(r.out, kN), 0.2, tolerance(0.2, kN));
  record_rate("reorder_0.2", overtaken_fraction(r.out, kN));
  // Held back by at most a few places: behind the next datagram that is not held itself.
  for (std::size_t i = 0; i < r.out.size(); ++i) {
    EXPECT_LE(std::abs(static_cast<long>(id_of(r.out[i])) - static_cast<long>(i)), 12) << i;
  }
}

TEST(LinkFaults, DelayAtItsRateAndByItsTime) {
  LinkFaultRates rates;
  rates.delay = 0.2;
  rates.delay_s = 0.05;
  rates.seed = 8;
  LinkFaults faults(rates);
  const Released r = push_numbered(faults, kN);
  ASSERT_EQ(r.out.size(), kN);
  int late = 0;
  for (double l : r.latency_s) {
    // On time, or delay_s late (popped at the first 1 ms push at or after its release; the last few at the end).
    EXPECT_TRUE(l == 0.0 || (l > 0.05 - 1e-9 && (l < 0.0511 || std::isinf(l)))) << l;
    late += l > 0.0;
  }
  EXPECT_NEAR(static_cast<double>(late) / kN, 0.2, tolerance(0.2, kN));
  record_rate("delay_0.2", static_cast<double>(late) / kN);
}

TEST(LinkFaults, AllTogetherAndTheSeedRepeats) {
  LinkFaultRates rates;
  rates.loss = rates.duplicate = rates.reorder = rates.delay = rates.corrupt = 0.1;
  rates.seed = 42;
  LinkFaults a(rates), b(rates);
  const Released ra = push_numbered(a, kN), rb = push_numbered(b, kN);
  EXPECT_EQ(ra.out, rb.out);
  rates.seed = 43;
  LinkFaults c(rates);
  EXPECT_NE(push_numbered(c, kN).out, ra.out);
  const LinkFaultCounts& n = a.counts();
  EXPECT_EQ(n.in, kN);
  EXPECT_EQ(n.out, ra.out.size());
  EXPECT_EQ(n.out, kN - n.lost + n.duplicated);
  const std::map<std::string, std::uint64_t> counted{{"lost", n.lost}, {"duplicated", n.duplicated},
      {"reordered", n.reordered}, {"delayed", n.delayed}, {"corrupted", n.corrupted}};
  for (const auto& [name, k] : counted) {
    EXPECT_NEAR(static_cast<double>(k) / kN, 0.1, 2.0 * tolerance(0.1, kN)) << name;  // of those not lost: 0.09
    record_rate("all_0.1_" + name, static_cast<double>(k) / kN);
  }
}

TEST(LinkFaults, RejectsRatesOutsideZeroToOne) {
  LinkFaultRates rates;
  rates.loss = 1.5;
  EXPECT_THROW(LinkFaults{rates}, std::invalid_argument);
  rates.loss = std::nan("");
  EXPECT_THROW(LinkFaults{rates}, std::invalid_argument);
}

// ---- the proxy over loopback ----------------------------------------------------------------

TEST(UdpFaultProxy, ForwardsBothWaysAndLosesAtItsRate) {
  link::UdpSocket vehicle(link::SocketAddress{0x7F000001u, 0});
  link::UdpSocket controller(link::SocketAddress{0x7F000001u, 0});
  LinkFaultRates up;
  up.loss = 0.2;
  up.seed = 7;
  UdpFaultProxy proxy(vehicle.local_address(), up);
  const std::uint32_t n = 3000;
  std::vector<int> seen(n, 0);
  std::optional<link::SocketAddress> proxy_back;
  auto drain = [&](double timeout_s) {
    while (auto d = vehicle.receive(timeout_s)) {
      ASSERT_EQ(d->bytes.size(), 16u);
      seen[id_of(d->bytes)]++;
      proxy_back = d->from;
      timeout_s = 0.0;
    }
  };
  for (std::uint32_t i = 0; i < n; ++i) {
    ASSERT_EQ(controller.send_to(numbered(i), proxy.address()), link::SendStatus::kSent);
    if (i % 20 == 19) drain(0.002);  // paced, so no socket buffer overflows
  }
  drain(0.2);
  int delivered = 0;
  for (int s : seen) {
    EXPECT_LE(s, 1);
    delivered += s;
  }
  EXPECT_NEAR(1.0 - static_cast<double>(delivered) / n, 0.2, tolerance(0.2, n));
  record_rate("proxy_loss_0.2", 1.0 - static_cast<double>(delivered) / n);
  EXPECT_EQ(static_cast<std::uint64_t>(delivered), proxy.to_upstream().out);
  ASSERT_TRUE(proxy_back.has_value());
  EXPECT_NE(*proxy_back, controller.local_address()) << "the vehicle should see the proxy as the sender";
  // Replies from the vehicle reach the controller (no faults that way).
  for (std::uint32_t i = 0; i < 50; ++i) ASSERT_EQ(vehicle.send_to(numbered(i), *proxy_back), link::SendStatus::kSent);
  int replies = 0;
  while (auto d = controller.receive(replies < 50 ? 1.0 : 0.05)) {
    EXPECT_EQ(d->from, proxy.address());
    EXPECT_EQ(id_of(d->bytes), static_cast<std::uint32_t>(replies));
    ++replies;
  }
  EXPECT_EQ(replies, 50);
}

}  // namespace
}  // namespace tidewatch::testing
