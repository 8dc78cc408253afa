#include "tidewatch/io/mat5_structure.hpp"

#include <zlib.h>

#include <cstdint>
#include <stdexcept>

namespace tidewatch::io {
namespace {

// Data types and array classes of the level-5 format (MATLAB "MAT-File Format", tables 1-1 and 1-3).
constexpr std::uint32_t kMiInt8 = 1, kMiInt32 = 5, kMiUint32 = 6, kMiMatrix = 14, kMiCompressed = 15;
constexpr std::uint32_t kClassCell = 1, kClassStruct = 2, kClassChar = 4, kClassDouble = 6,
                        kClassUint64 = 15;
constexpr int kMaxDepth = 16;

struct Problem : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One data element: its type and the span of its data.
struct Element {
  std::uint32_t type = 0;
  std::size_t data = 0;   ///< offset of the first data byte
  std::size_t bytes = 0;  ///< data bytes
  std::size_t next = 0;   ///< offset after the element (with padding)
};

class Walker {
 public:
  Walker(const std::string& b, bool big_endian) : b_(b), big_(big_endian) {}

  std::uint32_t u32(std::size_t at) const {
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) {
      const auto byte = static_cast<unsigned char>(b_[at + static_cast<std::size_t>(big_ ? 3 - k : k)]);
      v |= static_cast<std::uint32_t>(byte) << (8 * k);
    }
    return v;
  }

  /// The element at `at`, which must end by `end`.
  Element element(std::size_t at, std::size_t end) const {
    if (end - at < 8) throw Problem("a data element tag at byte " + std::to_string(at) + " is cut off");
    Element e;
    const std::uint32_t first = u32(at);
    if ((first >> 16) != 0) {  // small element: type and size in one word, data in the next four bytes
      e.type = first & 0xFFFF;
      e.bytes = first >> 16;
      if (e.bytes > 4) throw Problem("a small data element at byte " + std::to_string(at) + " declares " +
                                     std::to_string(e.bytes) + " bytes (at most 4)");
      e.data = at + 4;
      e.next = at + 8;
      return e;
    }
    e.type = first;
    e.bytes = u32(at + 4);
    e.data = at + 8;
    if (e.bytes > end - e.data) {
      throw Problem("a data element at byte " + std::to_string(at) + " declares " + std::to_string(e.bytes) +
                    " bytes, " + std::to_string(end - e.data) + " are left");
    }
    const std::size_t padded = (e.bytes + 7) / 8 * 8;
    e.next = e.data + (padded <= end - e.data ? padded : end - e.data);
    return e;
  }

  void matrix(const Element& m, int depth) const {
    if (depth > kMaxDepth) throw Problem("arrays nested more than " + std::to_string(kMaxDepth) + " deep");
    if (m.bytes == 0) return;  // an empty array
    const std::size_t end = m.data + m.bytes;
    const Element flags = element(m.data, end);
    if (flags.type != kMiUint32 || flags.bytes != 8) throw Problem("array flags at byte " + std::to_string(m.data) + " malformed");
    const std::uint32_t cls = u32(flags.data) & 0xFF;
    // Cells, structs, characters and numeric arrays only: sparse matrices, objects and function handles
    // are never annotations (and matio sizes a sparse matrix from counts of its own).
    if (!(cls == kClassCell || cls == kClassStruct || cls == kClassChar || (cls >= kClassDouble && cls <= kClassUint64))) {
      throw Problem("array class " + std::to_string(cls) + " at byte " + std::to_string(m.data) +
                    " (expected a struct, cell, char or numeric array)");
    }
    const Element dims = element(flags.next, end);
    if (dims.type != kMiInt32 || dims.bytes < 8 || dims.bytes % 4 != 0) {
      throw Problem("dimensions at byte " + std::to_string(flags.next) + " malformed");
    }
    std::uint64_t count = 1;
    for (std::size_t i = 0; i < dims.bytes / 4; ++i) {
      const auto d = static_cast<std::int32_t>(u32(dims.data + 4 * i));
      if (d < 0) throw Problem("negative dimension " + std::to_string(d) + " at byte " + std::to_string(dims.data));
      if (d != 0 && count > (std::uint64_t{1} << 62) / static_cast<std::uint64_t>(d)) count = std::uint64_t{1} << 62;
      else count *= static_cast<std::uint64_t>(d);
    }
    const Element name = element(dims.next, end);
    if (name.type != kMiInt8) throw Problem("array name at byte " + std::to_string(dims.next) + " malformed");
    const std::size_t contents = name.next;
    if (count > end - contents) {
      throw Problem("an array at byte " + std::to_string(m.data - 8) + " declares " + std::to_string(count) +
                    " elements in " + std::to_string(end - contents) + " bytes");
    }
    if (cls == kClassStruct) {
      fields(contents, end, count, depth);
    } else if (cls == kClassCell) {
      std::size_t at = contents;
      for (std::uint64_t i = 0; i < count; ++i) {
        const Element cell = element(at, end);
        if (cell.type != kMiMatrix) throw Problem("cell element at byte " + std::to_string(at) + " is not an array");
        matrix(cell, depth + 1);
        at = cell.next;
      }
    } else {
      for (std::size_t at = contents; at < end;) at = element(at, end).next;  // real (and imaginary) data
    }
  }

  void fields(std::size_t at, std::size_t end, std::uint64_t count, int depth) const {
    const Element len = element(at, end);
    if (len.type != kMiInt32 || len.bytes != 4) throw Problem("field name length at byte " + std::to_string(at) + " malformed");
    const std::uint32_t name_bytes = u32(len.data);
    const Element names = element(len.next, end);
    if (names.type != kMiInt8 || (name_bytes == 0 ? names.bytes != 0 : names.bytes % name_bytes != 0)) {
      throw Problem("field names at byte " + std::to_string(len.next) + " malformed");
    }
    const std::uint64_t n_fields = name_bytes == 0 ? 0 : names.bytes / name_bytes;
    if (n_fields != 0 && count > (end - names.next) / 8 / n_fields) {
      throw Problem("a struct at byte " + std::to_string(at) + " declares " + std::to_string(count) + " x " +
                    std::to_string(n_fields) + " fields in " + std::to_string(end - names.next) + " bytes");
    }
    std::size_t f = names.next;
    for (std::uint64_t i = 0; i < count * n_fields; ++i) {
      const Element field = element(f, end);
      if (field.type != kMiMatrix) throw Problem("struct field at byte " + std::to_string(f) + " is not an array");
      matrix(field, depth + 1);
      f = field.next;
    }
  }

 private:
  const std::string& b_;
  bool big_;
};

/// The zlib stream of a miCOMPRESSED element, inflated (at most kMaxMat5InflatedBytes).
std::string inflate_element(const std::string& b, const Element& e) {
  z_stream z{};
  if (inflateInit(&z) != Z_OK) throw Problem("zlib cannot be initialised");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(b.data() + e.data));
  z.avail_in = static_cast<uInt>(e.bytes);
  std::string out;
  char chunk[16384];
  int rc = Z_OK;
  while (rc == Z_OK) {
    z.next_out = reinterpret_cast<Bytef*>(chunk);
    z.avail_out = sizeof chunk;
    rc = inflate(&z, Z_NO_FLUSH);
    out.append(chunk, sizeof chunk - z.avail_out);
    if (out.size() > kMaxMat5InflatedBytes) rc = Z_MEM_ERROR;
    if (rc == Z_BUF_ERROR && z.avail_in == 0) break;
  }
  inflateEnd(&z);
  if (out.size() > kMaxMat5InflatedBytes) {
    throw Problem("a compressed element at byte " + std::to_string(e.data - 8) + " inflates to more than " +
                  std::to_string(kMaxMat5InflatedBytes >> 20) + " MiB");
  }
  if (rc != Z_STREAM_END) {
    throw Problem("the compressed element at byte " + std::to_string(e.data - 8) +
                  (rc == Z_BUF_ERROR || rc == Z_OK ? " is cut short" : " is corrupt (zlib)"));
  }
  return out;
}

}  // namespace

std::string mat5_structure_problem(const std::string& b) {
  if (b.size() < 128) {
    return "not a MATLAB .mat file, or truncated (" + std::to_string(b.size()) + " bytes; a .mat header has 128)";
  }
  // The writer stores the 16-bit value 'M' << 8 | 'I' in its byte order: "IM" = little-endian data.
  const bool big = b[126] == 'M' && b[127] == 'I';
  if (!big && !(b[126] == 'I' && b[127] == 'M')) {
    return "not a MATLAB .mat file of level 5 (no endian mark at byte 126)";
  }
  try {
    const Walker top(b, big);
    for (std::size_t at = 128; at < b.size();) {
      const Element e = top.element(at, b.size());
      if (e.type == kMiCompressed) {
        const std::string inner = inflate_element(b, e);
        const Walker w(inner, big);
        for (std::size_t i = 0; i < inner.size();) {
          const Element m = w.element(i, inner.size());
          if (m.type == kMiMatrix) w.matrix(m, 0);
          i = m.next;
        }
      } else if (e.type == kMiMatrix) {
        top.matrix(e, 0);
      }
      at = e.next;
    }
  } catch (const Problem& p) {
    return p.what();
  }
  return "";
}

}  // namespace tidewatch::io
