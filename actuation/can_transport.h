#pragma once
// The common interface of every CAN transport: SocketCAN raw sockets (on the car), UDP on loopback
// (software in the loop, between processes), an in-process bus (tests, single-process sim), and a
// SOCK_SEQPACKET socket pair carrying struct can_frame (tests of the SocketCAN frame path on
// machines without AF_CAN). Send and Receive are noexcept and allocate nothing; setup throws.
// Send may be called from one thread while another calls Receive.

#include <atomic>
#include <cstdint>

#include "actuation/can_frame.h"

namespace chicane::actuation {

enum class TransportStatus : std::uint8_t {
  kOk,
  kTimeout,  ///< no frame within the timeout
  kClosed,   ///< the peer or bus is gone
  kDropped,  ///< the frame could not be queued (receiver full) and was dropped
  kError,    ///< a system call failed (counted)
};
const char* ToString(TransportStatus s);

struct TransportCounters {
  std::uint64_t sent = 0;
  std::uint64_t received = 0;
  std::uint64_t send_errors = 0;
  std::uint64_t receive_errors = 0;
  std::uint64_t dropped = 0;    ///< frames lost to full queues
  std::uint64_t malformed = 0;  ///< datagrams or frames that could not be parsed
  std::uint64_t lost = 0;       ///< UDP: datagrams missing by sequence number
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;
  virtual TransportStatus Send(const CanFrame& frame) noexcept = 0;
  /// Waits up to timeout_s (0: poll) for one frame; sets frame->t_s to the receive time
  /// (kernel timestamp where the transport has one, CLOCK_REALTIME otherwise; the in-process bus
  /// keeps the sender's t_s).
  virtual TransportStatus Receive(CanFrame* frame, double timeout_s) noexcept = 0;
  TransportCounters counters() const noexcept;

 protected:
  struct AtomicCounters {
    std::atomic<std::uint64_t> sent{0}, received{0}, send_errors{0}, receive_errors{0}, dropped{0}, malformed{0}, lost{0};
  };
  AtomicCounters counters_;
};

/// CLOCK_REALTIME in seconds (the candump log's clock).
double WallClockSeconds() noexcept;

}  // namespace chicane::actuation
