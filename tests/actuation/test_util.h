#pragma once
// Helpers shared by the actuation tests: repository paths and an independent bit-by-bit reference
// of the DBC bit layout (walks bits one at a time, the way the DBC format describes them).

#include <cstdint>
#include <string>

namespace chicane::actuation::testing {

inline std::string RepoPath(const std::string& rel) { return std::string(CHICANE_SOURCE_DIR) + "/" + rel; }

/// Intel: bit i of the signal is frame bit start+i. Motorola: the signal's MSB is frame bit
/// `start`; the next lower bit is start-1, except from bit 0 of a byte, which continues at bit 7
/// of the next byte (start+15).
inline std::uint64_t ReferenceExtract(const std::uint8_t* data, unsigned start, unsigned len, bool intel) {
  std::uint64_t v = 0;
  unsigned pos = start;
  for (unsigned i = 0; i < len; ++i) {
    const std::uint64_t bit = (data[pos / 8] >> (pos % 8)) & 1u;
    if (intel) {
      v |= bit << i;
      ++pos;
    } else {
      v = (v << 1) | bit;
      pos = (pos % 8 == 0) ? pos + 15 : pos - 1;
    }
  }
  return v;
}

}  // namespace chicane::actuation::testing
