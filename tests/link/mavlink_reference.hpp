#pragma once
// Slow, obviously-correct MAVLink 2 helpers used only by the tests: a bit-by-bit CRC-16/MCRF4XX,
// CRC_EXTRA computed from a message definition, and a brute-force frame finder.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace tidewatch::link::reference {

/// CRC-16/MCRF4XX one bit at a time: reflected input and output, polynomial 0x1021 (reversed 0x8408),
/// initial value 0xFFFF, no final xor.
inline std::uint16_t crc_bitwise(const std::vector<std::uint8_t>& data, std::uint16_t crc = 0xFFFF) {
  for (std::uint8_t byte : data) {
    crc ^= byte;
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 1u) ? static_cast<std::uint16_t>((crc >> 1) ^ 0x8408u) : static_cast<std::uint16_t>(crc >> 1);
    }
  }
  return crc;
}

inline std::vector<std::uint8_t> bytes_of(const std::string& s) { return std::vector<std::uint8_t>(s.begin(), s.end()); }

/// CRC_EXTRA as the MAVLink generator defines it: CRC of "NAME " then, for each base (non-extension)
/// field in wire order, "type " and "name " (arrays would add their length byte), folded to 8 bits.
inline std::uint8_t crc_extra(const std::string& name, const std::vector<std::pair<std::string, std::string>>& fields) {
  std::uint16_t crc = crc_bitwise(bytes_of(name + " "));
  for (const auto& [type, field] : fields) {
    crc = crc_bitwise(bytes_of(type + " "), crc);
    crc = crc_bitwise(bytes_of(field + " "), crc);
  }
  return static_cast<std::uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

/// Checksum of a frame: bytes 1 .. end-2 then CRC_EXTRA.
inline std::uint16_t frame_crc(const std::vector<std::uint8_t>& frame_without_crc, std::uint8_t extra) {
  std::vector<std::uint8_t> covered(frame_without_crc.begin() + 1, frame_without_crc.end());
  covered.push_back(extra);
  return crc_bitwise(covered);
}

struct FoundFrame {
  std::size_t offset;
  std::vector<std::uint8_t> bytes;
};

/// Brute force: at every offset holding 0xFD try to read an unsigned frame of a known id
/// (extra(id) >= 0) whose checksum matches; on success jump past it, otherwise try the next offset.
template <class ExtraOf>
std::vector<FoundFrame> find_frames(const std::vector<std::uint8_t>& stream, ExtraOf extra_of) {
  std::vector<FoundFrame> out;
  std::size_t i = 0;
  while (i < stream.size()) {
    if (stream[i] == 0xFD && i + 12 <= stream.size()) {
      const std::size_t len = stream[i + 1];
      const std::size_t total = 10 + len + 2;
      const std::uint32_t id = stream[i + 7] | (stream[i + 8] << 8) | (stream[i + 9] << 16);
      const int extra = extra_of(id);
      if (stream[i + 2] == 0 && extra >= 0 && i + total <= stream.size()) {
        std::vector<std::uint8_t> f(stream.begin() + static_cast<long>(i), stream.begin() + static_cast<long>(i + total));
        std::vector<std::uint8_t> body(f.begin(), f.end() - 2);
        const std::uint16_t wire = static_cast<std::uint16_t>(f[total - 2] | (f[total - 1] << 8));
        if (frame_crc(body, static_cast<std::uint8_t>(extra)) == wire) {
          out.push_back({i, f});
          i += total;
          continue;
        }
      }
    }
    ++i;
  }
  return out;
}

}  // namespace tidewatch::link::reference
