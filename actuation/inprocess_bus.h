#pragma once
// A CAN bus inside one process: every frame one endpoint sends reaches every other endpoint (not
// the sender, as on CAN without loopback), through a bounded queue per endpoint (a full queue drops
// the frame and counts it). Frames keep the sender's t_s, so simulated time passes through.
// Connect() is setup (allocates); Send/Receive are noexcept and allocate nothing.

#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "actuation/can_transport.h"

namespace chicane::actuation {

class InProcessBus {
 public:
  explicit InProcessBus(std::size_t queue_capacity = 1024);
  /// A new endpoint. The bus state is shared, so endpoints may outlive the InProcessBus object.
  std::unique_ptr<CanTransport> Connect();

  struct State;

 private:
  std::shared_ptr<State> state_;
};

}  // namespace chicane::actuation
