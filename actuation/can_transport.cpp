#include "actuation/can_transport.h"

#include <ctime>

namespace chicane::actuation {

const char* ToString(TransportStatus s) {
  switch (s) {
    case TransportStatus::kOk: return "ok";
    case TransportStatus::kTimeout: return "timeout";
    case TransportStatus::kClosed: return "closed";
    case TransportStatus::kDropped: return "dropped";
    case TransportStatus::kError: return "error";
  }
  return "?";
}

TransportCounters CanTransport::counters() const noexcept {
  TransportCounters c;
  c.sent = counters_.sent.load();
  c.received = counters_.received.load();
  c.send_errors = counters_.send_errors.load();
  c.receive_errors = counters_.receive_errors.load();
  c.dropped = counters_.dropped.load();
  c.malformed = counters_.malformed.load();
  c.lost = counters_.lost.load();
  return c;
}

double WallClockSeconds() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace chicane::actuation
