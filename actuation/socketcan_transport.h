#pragma once
// CAN frames as Linux struct can_frame over a file descriptor: SocketCAN raw sockets
// (SocketCanTransport) and, for tests on machines without AF_CAN, a SOCK_SEQPACKET socket pair
// that carries the same struct (CreateCanFramePair).

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "actuation/can_transport.h"

namespace chicane::actuation {

/// struct can_frame <-> CanFrame, with the SocketCAN flag bits (EFF, RTR, ERR) in can_id.
void ToLinuxCanFrame(const CanFrame& in, void* linux_can_frame) noexcept;
void FromLinuxCanFrame(const void* linux_can_frame, CanFrame* out) noexcept;

/// A transport over a datagram-like fd carrying one struct can_frame per read/write. Takes
/// ownership of the fd.
class FdCanTransport : public CanTransport {
 public:
  explicit FdCanTransport(int fd);
  ~FdCanTransport() override;
  FdCanTransport(const FdCanTransport&) = delete;
  FdCanTransport& operator=(const FdCanTransport&) = delete;

  TransportStatus Send(const CanFrame& frame) noexcept override;
  TransportStatus Receive(CanFrame* frame, double timeout_s) noexcept override;
  int fd() const { return fd_; }

 protected:
  int fd_ = -1;
};

struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;  ///< received if (frame id & mask) == (id & mask)
  bool extended = false;
};

struct SocketCanOptions {
  std::string interface = "can0";
  std::vector<CanFilter> filters;   ///< empty: receive everything
  bool receive_error_frames = true; ///< CAN_RAW_ERR_FILTER = CAN_ERR_MASK
  bool receive_own_messages = false;
  bool kernel_timestamps = true;    ///< SO_TIMESTAMP
};

class SocketCanTransport : public FdCanTransport {
 public:
  /// Opens and binds a raw CAN socket. Throws std::runtime_error with a clear message when the
  /// interface does not exist, the kernel has no AF_CAN (errno EAFNOSUPPORT), or a socket option
  /// or bind fails.
  explicit SocketCanTransport(const SocketCanOptions& options);
};

/// Two connected endpoints (AF_UNIX SOCK_SEQPACKET) carrying struct can_frame.
std::pair<std::unique_ptr<FdCanTransport>, std::unique_ptr<FdCanTransport>> CreateCanFramePair();

}  // namespace chicane::actuation
