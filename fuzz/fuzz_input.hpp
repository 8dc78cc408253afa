#pragma once
// What every fuzz target shares: the input as a string, and a scratch file for readers that need a path.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace tidewatch::fuzz {

inline std::string as_string(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// One file per process, rewritten with each input (libFuzzer runs inputs one after another).
inline const std::string& scratch_file(const char* suffix) {
  static const std::string path = [&] {
    std::string p = "/tmp/tidewatch_fuzz_" + std::to_string(::getpid()) + suffix;
    std::atexit([] { std::remove(scratch_file("").c_str()); });
    return p;
  }();
  return path;
}

inline const std::string& write_scratch(const std::uint8_t* data, std::size_t size, const char* suffix) {
  const std::string& path = scratch_file(suffix);
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

}  // namespace tidewatch::fuzz
