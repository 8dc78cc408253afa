#include "tidewatch/link/sender_parsers.hpp"

#include <algorithm>
#include <stdexcept>

namespace tidewatch::link {

namespace {

void add(ParserStats& total, const ParserStats& s) {
  total.frames_ok += s.frames_ok;
  total.crc_errors += s.crc_errors;
  total.unknown_messages += s.unknown_messages;
  total.rejected_incompat += s.rejected_incompat;
  total.discarded_bytes += s.discarded_bytes;
  total.sequence_gaps += s.sequence_gaps;
}

}  // namespace

SenderParsers::SenderParsers(std::size_t max_senders) : max_senders_(max_senders) {
  if (max_senders_ == 0) throw std::invalid_argument("sender parsers: max_senders = 0; expected at least 1");
  entries_.reserve(max_senders_);
}

std::vector<Frame> SenderParsers::push(const SocketAddress& from, const std::uint8_t* data, std::size_t n) {
  Entry& e = entry_for(from);
  ++datagrams_;
  ++e.info.datagrams;
  e.info.last_heard = ++clock_;
  std::vector<Frame> frames = e.parser.push(data, n);
  if (!frames.empty()) {
    e.info.verified = true;
    e.info.frames_ok += frames.size();
  }
  return frames;
}

SenderParsers::Entry& SenderParsers::entry_for(const SocketAddress& from) {
  for (Entry& e : entries_) {
    if (e.info.address == from) return e;
  }
  if (entries_.size() >= max_senders_) evict_one();
  ++senders_seen_;
  entries_.push_back(Entry{});
  entries_.back().info.address = from;
  return entries_.back();
}

void SenderParsers::evict_one() {
  // The least recently heard unverified sender; if every sender is verified, the least recently heard.
  auto older = [](const Entry& a, const Entry& b) { return a.info.last_heard < b.info.last_heard; };
  auto victim = entries_.end();
  for (auto it = entries_.begin(); it != entries_.end(); ++it) {
    if (!it->info.verified && (victim == entries_.end() || older(*it, *victim))) victim = it;
  }
  if (victim == entries_.end()) victim = std::min_element(entries_.begin(), entries_.end(), older);
  Entry& v = *victim;
  v.parser.reset();  // a partial frame counts as discarded
  add(evicted_parsers_, v.parser.stats());
  ++evictions_;
  if (v.info.verified) ++evicted_verified_;
  entries_.erase(victim);
}

bool SenderParsers::verified(const SocketAddress& address) const {
  for (const Entry& e : entries_) {
    if (e.info.address == address) return e.info.verified;
  }
  return false;
}

std::vector<SocketAddress> SenderParsers::verified_senders() const {
  std::vector<const Entry*> v;
  for (const Entry& e : entries_) {
    if (e.info.verified) v.push_back(&e);
  }
  std::sort(v.begin(), v.end(), [](const Entry* a, const Entry* b) { return a->info.last_heard > b->info.last_heard; });
  std::vector<SocketAddress> out;
  out.reserve(v.size());
  for (const Entry* e : v) out.push_back(e->info.address);
  return out;
}

std::vector<SenderInfo> SenderParsers::senders() const {
  std::vector<SenderInfo> out;
  out.reserve(entries_.size());
  for (const Entry& e : entries_) out.push_back(e.info);
  return out;
}

SenderParserStats SenderParsers::stats() const {
  SenderParserStats s;
  s.parser = evicted_parsers_;
  for (const Entry& e : entries_) add(s.parser, e.parser.stats());
  s.datagrams = datagrams_;
  s.senders_seen = senders_seen_;
  s.evictions = evictions_;
  s.evicted_verified = evicted_verified_;
  return s;
}

}  // namespace tidewatch::link
