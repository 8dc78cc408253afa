#pragma once
// Link faults for tests: a seeded model of what a radio or tether link does to datagrams (loss,
// duplication, reordering, delay, corruption at set rates), and a UDP proxy on loopback that applies it
// between a controller and a vehicle.
//
// LinkFaults is pure (no sockets, no clock of its own): push() takes a datagram and the caller's time,
// pop_due() returns what is due by then, in order. Each datagram draws its faults independently:
//   1. loss        with probability `loss`: nothing is sent, nothing else is drawn;
//   2. corruption  with probability `corrupt`: one random bit of one random byte is flipped;
//   3. duplication with probability `duplicate`: a second identical copy follows the first;
//   4. delay       with probability `delay`: released `delay_s` later (later datagrams overtake it);
//   5. reordering  with probability `reorder`: held back and released right after the next datagram
//      that is not held itself (or after `reorder_hold_s` if none comes); its own delay is replaced
//      by that datagram's.
// The random numbers come from a 64-bit Mersenne Twister seeded from `seed`, turned into [0, 1) with
// 53-bit arithmetic of this file, so a seed gives the same faults on every platform.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tidewatch/link/udp.hpp"

namespace tidewatch::testing {

struct LinkFaultRates {
  double loss = 0.0;        ///< probability a datagram is lost
  double duplicate = 0.0;   ///< probability it is delivered twice
  double reorder = 0.0;     ///< probability it is held back behind the next datagram
  double delay = 0.0;       ///< probability it is delayed by delay_s
  double corrupt = 0.0;     ///< probability one bit of it is flipped
  double delay_s = 0.05;    ///< extra delay of a delayed datagram
  double reorder_hold_s = 0.2;  ///< a held datagram is released after this even if nothing follows
  std::uint64_t seed = 1;

  void validate() const {
    for (double p : {loss, duplicate, reorder, delay, corrupt}) {
      if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("link faults: a rate outside [0, 1]");
    }
    if (!(delay_s >= 0.0) || !(reorder_hold_s >= 0.0)) throw std::invalid_argument("link faults: a negative time");
  }
};

/// What the faults did, per kind.
struct LinkFaultCounts {
  std::uint64_t in = 0;
  std::uint64_t out = 0;  ///< datagrams released (duplicates included)
  std::uint64_t lost = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;
  std::uint64_t delayed = 0;
  std::uint64_t corrupted = 0;
};

class LinkFaults {
 public:
  explicit LinkFaults(const LinkFaultRates& rates) : rates_(rates), rng_(rates.seed) { rates_.validate(); }

  void push(std::vector<std::uint8_t> datagram, double now_s) {
    ++counts_.in;
    if (chance(rates_.loss)) {
      ++counts_.lost;
      return;
    }
    if (chance(rates_.corrupt) && !datagram.empty()) {
      const std::size_t byte = static_cast<std::size_t>(rng_() % datagram.size());
      datagram[byte] = static_cast<std::uint8_t>(datagram[byte] ^ (1u << (rng_() % 8)));
      ++counts_.corrupted;
    }
    const bool twice = chance(rates_.duplicate);
    const bool late = chance(rates_.delay);
    const bool held = chance(rates_.reorder);
    const double release = now_s + (late ? rates_.delay_s : 0.0);
    if (twice) ++counts_.duplicated;
    if (late) ++counts_.delayed;
    if (held) ++counts_.reordered;
    for (int copy = 0; copy < (twice ? 2 : 1); ++copy) {
      queue_.push_back(Pending{held ? now_s + rates_.reorder_hold_s : release, order_++, held, datagram});
    }
    if (held) return;
    // The datagrams held back so far go right after this one (and its duplicate), in their own order.
    for (Pending& p : queue_) {
      if (p.held) {
        p.held = false;
        p.release_s = release;
        p.order = order_++;
      }
    }
  }

  /// The datagrams due at `now_s`, in release order.
  std::vector<std::vector<std::uint8_t>> pop_due(double now_s) {
    std::vector<std::vector<std::uint8_t>> out;
    std::stable_sort(queue_.begin(), queue_.end(), [](const Pending& a, const Pending& b) {
      return a.release_s < b.release_s || (a.release_s == b.release_s && a.order < b.order);
    });
    while (!queue_.empty() && queue_.front().release_s <= now_s) {
      out.push_back(std::move(queue_.front().bytes));
      queue_.pop_front();
      ++counts_.out;
    }
    return out;
  }
  /// The release time of the next datagram, if any is queued.
  std::optional<double> next_release_s() const {
    std::optional<double> t;
    for (const Pending& p : queue_) t = t ? std::min(*t, p.release_s) : p.release_s;
    return t;
  }
  std::size_t queued() const { return queue_.size(); }
  const LinkFaultCounts& counts() const { return counts_; }

 private:
  struct Pending {
    double release_s;
    std::uint64_t order;
    bool held;
    std::vector<std::uint8_t> bytes;
  };
  bool chance(double p) {
    if (p <= 0.0) return false;
    const double u = static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0);  // [0, 1), 53 bits
    return u < p;
  }

  LinkFaultRates rates_;
  std::mt19937_64 rng_;
  std::deque<Pending> queue_;
  std::uint64_t order_ = 0;
  LinkFaultCounts counts_;
};

/// A UDP proxy on loopback with LinkFaults in each direction. The controller sends to address();
/// the proxy forwards to `upstream` from its own socket (so the vehicle sees the proxy as the sender)
/// and forwards the replies to the address the controller last sent from. Runs on its own thread from
/// construction to destruction; latency without delay faults is at most about 1 ms.
class UdpFaultProxy {
 public:
  UdpFaultProxy(const link::SocketAddress& upstream, const LinkFaultRates& to_upstream,
                const LinkFaultRates& to_controller = {})
      : upstream_(upstream),
        front_(link::SocketAddress{0x7F000001u, 0}),
        back_(link::SocketAddress{0x7F000001u, 0}),
        up_(to_upstream),
        down_(to_controller),
        start_(std::chrono::steady_clock::now()) {
    thread_ = std::thread([this] { run(); });
  }
  ~UdpFaultProxy() {
    stop_ = true;
    thread_.join();
  }
  UdpFaultProxy(const UdpFaultProxy&) = delete;
  UdpFaultProxy& operator=(const UdpFaultProxy&) = delete;

  /// Where the controller sends.
  link::SocketAddress address() const { return front_.local_address(); }
  std::string endpoint() const { return "udp:" + address().to_string(); }
  LinkFaultCounts to_upstream() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return up_.counts();
  }
  LinkFaultCounts to_controller() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return down_.counts();
  }

 private:
  double now_s() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  void run() {
    while (!stop_) {
      // Wait up to 1 ms for the controller, then take whatever else is queued on both sides.
      bool any = false;
      for (int i = 0; i < 256; ++i) {
        auto d = front_.receive(i == 0 && !any ? 0.001 : 0.0);
        if (!d) break;
        any = true;
        controller_ = d->from;
        std::lock_guard<std::mutex> lock(mutex_);
        up_.push(std::move(d->bytes), now_s());
      }
      for (int i = 0; i < 256; ++i) {
        auto d = back_.receive(0.0);
        if (!d) break;
        if (d->from != upstream_) continue;
        std::lock_guard<std::mutex> lock(mutex_);
        down_.push(std::move(d->bytes), now_s());
      }
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto& bytes : up_.pop_due(now_s())) back_.send_to(bytes, upstream_);
      for (auto& bytes : down_.pop_due(now_s())) {
        if (controller_) front_.send_to(bytes, *controller_);
      }
    }
  }

  link::SocketAddress upstream_;
  link::UdpSocket front_;
  link::UdpSocket back_;
  LinkFaults up_;
  LinkFaults down_;
  std::optional<link::SocketAddress> controller_;
  std::chrono::steady_clock::time_point start_;
  mutable std::mutex mutex_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace tidewatch::testing
