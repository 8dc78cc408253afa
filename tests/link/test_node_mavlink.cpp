// Cross-check against an independent MAVLink 2 implementation: the npm package node-mavlink decodes
// the frames tidewatch produces, and tidewatch decodes (and re-encodes byte for byte) the frames
// node-mavlink produces. The package is installed by this test with `npm ci` from
// tests/link/node/package-lock.json into tests/link/node/node_modules (git-ignored) when missing.
// Without node or npm the tests are skipped with a message.
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "tidewatch/link/ardusub.hpp"
#include "tidewatch/link/mavlink.hpp"

namespace tidewatch::link {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

struct CommandResult {
  int status = -1;
  std::string output;
};

CommandResult run(const std::string& command) {
  CommandResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) r.output.append(buffer, n);
  r.status = ::pclose(pipe);
  return r;
}

bool have(const std::string& tool) { return run("command -v " + tool + " >/dev/null").status == 0; }

const fs::path kNodeDir = fs::path(TIDEWATCH_SOURCE_DIR) / "tests" / "link" / "node";

class NodeMavlink : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have("node") || !have("npm")) {
      GTEST_SKIP() << "node and npm are not installed: the node-mavlink cross-check did not run";
    }
    if (!fs::exists(kNodeDir / "node_modules" / "node-mavlink" / "package.json")) {
      // Several test processes may start at once (ctest -j): serialise the install when flock exists.
      const std::string install = "cd '" + kNodeDir.string() +
                                  "' && { [ -f node_modules/node-mavlink/package.json ] || "
                                  "npm ci --no-audit --no-fund --loglevel=error; }";
      const std::string lock = (fs::temp_directory_path() / "tidewatch-node-mavlink.lock").string();
      const CommandResult r = have("flock") ? run("flock '" + lock + "' sh -c \"" + install + "\"") : run(install);
      ASSERT_EQ(r.status, 0) << "npm ci in " << kNodeDir << " failed:\n" << r.output;
    }
    dir_ = fs::temp_directory_path() / ("tidewatch-node-mavlink-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }

  std::vector<nlohmann::json> node(const std::string& mode, const fs::path& file) {
    const CommandResult r = run("cd '" + kNodeDir.string() + "' && node crosscheck.cjs " + mode + " '" + file.string() + "'");
    EXPECT_EQ(r.status, 0) << r.output;
    std::vector<nlohmann::json> lines;
    std::istringstream in(r.output);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      try {
        lines.push_back(nlohmann::json::parse(line));
      } catch (const std::exception&) {
        ADD_FAILURE() << "node printed a line that is not JSON: " << line;
      }
    }
    return lines;
  }

  fs::path dir_;
};

void write_file(const fs::path& p, const Bytes& b) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

Bytes read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

nlohmann::json fields_of(const ManualControl& m) {
  return {{"x", m.x},           {"y", m.y},
          {"z", m.z},           {"r", m.r},
          {"buttons", m.buttons}, {"target", m.target},
          {"buttons2", m.buttons2}, {"enabled_extensions", m.enabled_extensions},
          {"s", m.s},           {"t", m.t},
          {"aux1", m.aux[0]},   {"aux2", m.aux[1]},
          {"aux3", m.aux[2]},   {"aux4", m.aux[3]},
          {"aux5", m.aux[4]},   {"aux6", m.aux[5]}};
}
nlohmann::json fields_of(const RcChannelsOverride& m) {
  nlohmann::json j = {{"target_system", m.target_system}, {"target_component", m.target_component}};
  for (std::size_t i = 0; i < 18; ++i) j["chan" + std::to_string(i + 1) + "_raw"] = m.chan_raw[i];
  return j;
}
nlohmann::json fields_of(const Heartbeat& m) {
  return {{"custom_mode", m.custom_mode}, {"type", m.type},
          {"autopilot", m.autopilot},     {"base_mode", m.base_mode},
          {"system_status", m.system_status}, {"mavlink_version", m.mavlink_version}};
}

TEST_F(NodeMavlink, DecodesTheFramesWeProduce) {
  std::mt19937 rng(2024);
  std::uniform_int_distribution<int> unit(-1000, 1000), pulse(1100, 1900), coin(0, 3);
  FrameEncoder enc(255, 190);
  Bytes stream;
  std::vector<std::pair<std::uint32_t, nlohmann::json>> expected;
  auto add = [&](const auto& message) {
    const Bytes f = enc.encode(message);
    stream.insert(stream.end(), f.begin(), f.end());
    expected.emplace_back(std::decay_t<decltype(message)>::kId, fields_of(message));
  };
  add(Heartbeat{});
  add(neutral_manual_control());
  add(neutral_rc_override());
  for (int i = 0; i < 40; ++i) {
    const Setpoints u{unit(rng) / 1000.0, unit(rng) / 1000.0, unit(rng) / 1000.0};
    ManualControl m = manual_control_from_setpoints(u);
    if (coin(rng) == 0) {
      m.buttons = static_cast<std::uint16_t>(pulse(rng));
      m.aux[static_cast<std::size_t>(coin(rng))] = static_cast<std::int16_t>(unit(rng));
      m.t = static_cast<std::int16_t>(unit(rng));
    }
    add(m);
    RcChannelsOverride rc = rc_override_from_setpoints(u);
    if (coin(rng) == 0) rc.chan_raw[8 + static_cast<std::size_t>(coin(rng))] = static_cast<std::uint16_t>(pulse(rng));
    add(rc);
    if (i % 10 == 0) {
      Heartbeat hb;
      hb.custom_mode = static_cast<std::uint32_t>(pulse(rng)) * 1000003u;
      add(hb);
    }
  }
  // A corrupted frame at the end: node-mavlink must reject it as we do.
  ManualControl last = manual_control_from_setpoints({0.5, 0.5, 0.5});
  Bytes bad = enc.encode(last);
  bad[11] ^= 0x40;
  stream.insert(stream.end(), bad.begin(), bad.end());

  const fs::path file = dir_ / "ours.bin";
  write_file(file, stream);
  const auto lines = node("decode", file);
  ASSERT_EQ(lines.size(), expected.size() + 1) << "one line per valid frame plus the summary";
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& l = lines[i];
    EXPECT_EQ(l["msgid"], expected[i].first) << "frame " << i;
    EXPECT_EQ(l["seq"], static_cast<int>(i % 256));
    EXPECT_EQ(l["sysid"], 255);
    EXPECT_EQ(l["compid"], 190);
    EXPECT_EQ(l["fields"], expected[i].second) << "frame " << i << " node: " << l.dump();
  }
  const auto& summary = lines.back()["summary"];
  EXPECT_EQ(summary["valid"], expected.size());
  EXPECT_GE(summary["invalid"].get<int>(), 1) << "the corrupted frame was accepted by node-mavlink";

  FrameParser ours;
  EXPECT_EQ(ours.push(stream).size(), expected.size());
  EXPECT_EQ(ours.stats().crc_errors, 1u);
}

TEST_F(NodeMavlink, WeDecodeAndReproduceItsFrames) {
  const fs::path file = dir_ / "node.bin";
  const auto lines = node("encode", file);
  const Bytes stream = read_file(file);
  ASSERT_FALSE(lines.empty());
  ASSERT_FALSE(stream.empty());
  FrameParser parser;
  const auto frames = parser.push(stream);
  ASSERT_EQ(frames.size(), lines.size());
  EXPECT_EQ(parser.stats().frames_dropped(), 0u);
  EXPECT_EQ(parser.stats().discarded_bytes, 0u);
  Bytes reencoded;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Frame& f = frames[i];
    const auto& l = lines[i];
    EXPECT_EQ(f.msgid, l["msgid"].get<std::uint32_t>());
    EXPECT_EQ(f.seq, l["seq"].get<int>());
    EXPECT_EQ(f.payload.size(), l["len"].get<std::size_t>()) << "same MAVLink 2 truncation, frame " << i;
    const FrameHeader h{f.seq, f.sysid, f.compid, f.compat_flags};
    Bytes again;
    if (auto m = decode<ManualControl>(f)) {
      EXPECT_EQ(fields_of(*m), l["fields"]) << "frame " << i;
      again = encode(*m, h);
    } else if (auto rc = decode<RcChannelsOverride>(f)) {
      EXPECT_EQ(fields_of(*rc), l["fields"]) << "frame " << i;
      again = encode(*rc, h);
    } else if (auto hb = decode<Heartbeat>(f)) {
      EXPECT_EQ(fields_of(*hb), l["fields"]) << "frame " << i;
      again = encode(*hb, h);
    } else {
      ADD_FAILURE() << "unexpected message id " << f.msgid;
    }
    reencoded.insert(reencoded.end(), again.begin(), again.end());
  }
  EXPECT_EQ(reencoded, stream) << "our encoder reproduces node-mavlink's frames byte for byte";
}

}  // namespace
}  // namespace tidewatch::link
