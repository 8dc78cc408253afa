#pragma once
// A structural check of MATLAB level-5 .mat files, run before libmatio touches them.
//
// matio trusts the file: it allocates what a dimensions or name field says before reading the data
// (a 283-byte file made it ask for 4 GB), and it reads a file cut inside its last element without
// complaint. This walk checks every data element against the bytes that actually hold it:
//   - the 128-byte header, then top-level elements (miMATRIX, or miCOMPRESSED whose zlib stream is
//     inflated here, at most kMaxMat5InflatedBytes, and must end cleanly);
//   - each tag's byte count fits its parent (small elements: at most 4 bytes), elements 8-byte aligned;
//   - in each miMATRIX: array flags, dimensions (rank >= 2, each >= 0), name, then the contents; the
//     number of elements (product of the dimensions, overflow-checked) may not exceed the bytes of the
//     contents (every element takes at least one byte); struct field names and fields, and cell
//     elements, are walked the same way, at most 16 levels deep; only struct, cell, char and numeric
//     arrays are accepted (no sparse matrices, objects or function handles).
#include <cstddef>
#include <string>

namespace tidewatch::io {

inline constexpr std::size_t kMaxMat5InflatedBytes = std::size_t{64} << 20;

/// "" when `bytes` is a well-formed level-5 MAT file as described above, else what is wrong (with the
/// byte offset). Not a level-5 file (no "IM"/"MI" endian mark) is reported as such.
std::string mat5_structure_problem(const std::string& bytes);

}  // namespace tidewatch::io
