#include "actuation/inprocess_bus.h"

#include <algorithm>
#include <chrono>

namespace chicane::actuation {

namespace {

class Endpoint;

}  // namespace

struct InProcessBus::State {
  std::size_t capacity = 0;
  std::mutex mutex;  // guards endpoints
  std::vector<Endpoint*> endpoints;
};

namespace {

class Endpoint : public CanTransport {
 public:
  Endpoint(std::shared_ptr<InProcessBus::State> bus, std::size_t capacity) : bus_(std::move(bus)), queue_(capacity) {
    std::lock_guard<std::mutex> lock(bus_->mutex);
    bus_->endpoints.push_back(this);
  }
  ~Endpoint() override {
    std::lock_guard<std::mutex> lock(bus_->mutex);
    auto& e = bus_->endpoints;
    e.erase(std::remove(e.begin(), e.end(), this), e.end());
  }

  TransportStatus Send(const CanFrame& frame) noexcept override {
    bool dropped = false;
    {
      std::lock_guard<std::mutex> lock(bus_->mutex);
      for (Endpoint* e : bus_->endpoints)
        if (e != this && !e->Push(frame)) dropped = true;
    }
    counters_.sent.fetch_add(1);
    if (dropped) {
      counters_.dropped.fetch_add(1);
      return TransportStatus::kDropped;
    }
    return TransportStatus::kOk;
  }

  TransportStatus Receive(CanFrame* frame, double timeout_s) noexcept override {
    std::unique_lock<std::mutex> lock(mutex_);
    if (count_ == 0 && timeout_s > 0.0) {
      cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return count_ > 0; });
    }
    if (count_ == 0) return TransportStatus::kTimeout;
    *frame = queue_[head_];
    head_ = (head_ + 1) % queue_.size();
    --count_;
    counters_.received.fetch_add(1);
    return TransportStatus::kOk;
  }

 private:
  bool Push(const CanFrame& f) noexcept {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (count_ == queue_.size()) return false;
      queue_[(head_ + count_) % queue_.size()] = f;
      ++count_;
    }
    cv_.notify_one();
    return true;
  }

  std::shared_ptr<InProcessBus::State> bus_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<CanFrame> queue_;
  std::size_t head_ = 0, count_ = 0;
};

}  // namespace

InProcessBus::InProcessBus(std::size_t queue_capacity) : state_(std::make_shared<State>()) {
  state_->capacity = std::max<std::size_t>(1, queue_capacity);
}

std::unique_ptr<CanTransport> InProcessBus::Connect() { return std::make_unique<Endpoint>(state_, state_->capacity); }

}  // namespace chicane::actuation
