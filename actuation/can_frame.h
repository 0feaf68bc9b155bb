#pragma once
// One classic CAN frame as every transport, log and codec in actuation/ sees it.

#include <array>
#include <cstdint>

namespace chicane::actuation {

inline constexpr std::uint8_t kCanMaxDataBytes = 8;

struct CanFrame {
  double t_s = 0.0;             ///< receive or send time (transport's clock; logs: wall time)
  std::uint32_t id = 0;         ///< 11-bit (standard) or 29-bit (extended) identifier
  bool extended = false;
  bool rtr = false;             ///< remote transmission request (no data)
  bool error = false;           ///< error frame: id holds the SocketCAN error class bits
  std::uint8_t len = 0;         ///< payload bytes, 0..8
  std::array<std::uint8_t, kCanMaxDataBytes> data{};
};

inline bool SamePayload(const CanFrame& a, const CanFrame& b) {
  if (a.id != b.id || a.extended != b.extended || a.rtr != b.rtr || a.error != b.error || a.len != b.len) return false;
  for (std::uint8_t i = 0; i < a.len; ++i)
    if (a.data[i] != b.data[i]) return false;
  return true;
}

}  // namespace chicane::actuation
