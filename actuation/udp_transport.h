#pragma once
// CAN frames between processes over UDP (software-in-the-loop runs), in the wire format of the
// cannelloni SocketCAN-over-Ethernet tunnel, UDP format version 2 (github.com/mguentner/cannelloni,
// doc/udp_format.md), so a cannelloni instance bridging a vcan interface can talk to it:
//
//   datagram = header, then `count` frames; all multi-byte fields big-endian (network order)
//   header:  u8 version (= 2) | u8 op_code (0 = DATA) | u8 seq_no (per datagram, wraps) | u16 count
//   frame:   u32 can_id (SocketCAN flags: 0x80000000 EFF, 0x40000000 RTR, 0x20000000 ERR)
//            | u8 len (0..8; the 0x80 CAN FD bit is never set by us and rejected on receive)
//            | len data bytes (none for RTR frames)
//
// No timestamps travel; the receiver stamps frames with CLOCK_REALTIME on arrival. Lost datagrams
// are counted from gaps in seq_no. Binds to 127.0.0.1 by default.

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "actuation/can_transport.h"

namespace chicane::actuation {

struct UdpTransportOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t local_port = 0;  ///< 0: an ephemeral port (see local_port())
  std::string remote_address = "127.0.0.1";
  std::uint16_t remote_port = 0;  ///< 0: no remote yet (Send fails until SetRemote)
};

class UdpCanTransport : public CanTransport {
 public:
  static constexpr std::uint8_t kVersion = 2;
  static constexpr std::uint8_t kOpData = 0;
  static constexpr std::size_t kMaxFramesPerDatagram = 128;

  /// Throws std::runtime_error naming the address if the socket cannot be created or bound.
  explicit UdpCanTransport(const UdpTransportOptions& options);
  ~UdpCanTransport() override;
  UdpCanTransport(const UdpCanTransport&) = delete;
  UdpCanTransport& operator=(const UdpCanTransport&) = delete;

  void SetRemote(const std::string& address, std::uint16_t port);
  std::uint16_t local_port() const { return local_port_; }

  TransportStatus Send(const CanFrame& frame) noexcept override;
  /// One datagram for all frames (at most kMaxFramesPerDatagram).
  TransportStatus SendBatch(std::span<const CanFrame> frames) noexcept;
  TransportStatus Receive(CanFrame* frame, double timeout_s) noexcept override;

  /// Encodes frames into buf (cannelloni v2); returns the byte count, 0 if it does not fit.
  static std::size_t EncodeDatagram(std::span<const CanFrame> frames, std::uint8_t seq, std::span<std::uint8_t> buf) noexcept;
  /// Decodes a datagram; returns the number of frames, or -1 if malformed.
  static int DecodeDatagram(std::span<const std::uint8_t> buf, std::span<CanFrame> frames, std::uint8_t* seq) noexcept;

 private:
  int fd_ = -1;
  std::uint16_t local_port_ = 0;
  std::array<std::uint8_t, 16> remote_{};  // sockaddr_in storage
  bool has_remote_ = false;
  std::uint8_t tx_seq_ = 0;
  bool have_rx_seq_ = false;
  std::uint8_t rx_seq_ = 0;
  std::array<std::uint8_t, 65536> rx_buf_{};
  std::array<std::uint8_t, 5 + kMaxFramesPerDatagram * 13> tx_buf_{};
  std::array<CanFrame, kMaxFramesPerDatagram> pending_{};
  std::size_t pending_count_ = 0, pending_next_ = 0;
};

}  // namespace chicane::actuation
