#include "actuation/can_writer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace chicane::actuation {

namespace {

const CanWriterOptions& Checked(const CanWriterOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::runtime_error("CanWriterOptions: " + error);
  return o;
}

}  // namespace

const char* ToString(WriterState s) {
  switch (s) {
    case WriterState::kWaitingForFirstCommand: return "waiting_for_first_command";
    case WriterState::kForwarding: return "forwarding";
    case WriterState::kControlledStop: return "controlled_stop";
  }
  return "?";
}

bool CanWriterOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(command_timeout_s > 0.0)) return fail("command_timeout_s must be > 0");
  if (!(stop_period_s > 0.0)) return fail("stop_period_s must be > 0");
  if (!(stop_brake_kPa >= 0.0)) return fail("stop_brake_kPa must be >= 0");
  if (!(stop_brake_rate_kPa_per_s > 0.0)) return fail("stop_brake_rate_kPa_per_s must be > 0");
  return true;
}

double CanWriter::SteadySeconds() noexcept {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

CanWriter::CanWriter(RaptorInterface* raptor, CanTransport* transport, const CanWriterOptions& options, Clock clock)
    : raptor_(raptor), transport_(transport), options_(Checked(options)), clock_(clock), frames_(raptor->frames_per_cycle()) {
  if (raptor_ == nullptr || transport_ == nullptr) throw std::runtime_error("CanWriter: null interface or transport");
}

CanWriter::~CanWriter() { Stop(); }

void CanWriter::Submit(const RaptorCommand& command) noexcept {
  {
    std::lock_guard<std::mutex> lock(slot_mutex_);
    slot_command_ = command;
    ++slot_seq_;
  }
  slot_cv_.notify_one();
}

void CanWriter::Reset() noexcept { reset_requested_.store(true); }

void CanWriter::SendCycle(double now_s) noexcept {
  const CycleResult r = raptor_->EncodeCycle(now_s, frames_);
  for (std::size_t i = 0; i < r.frames; ++i)
    if (transport_->Send(frames_[i]) != TransportStatus::kOk) ++counters_work_.send_failures;
}

std::size_t CanWriter::Poll(double now_s) noexcept {
  CanFrame in;
  while (transport_->Receive(&in, 0.0) == TransportStatus::kOk) {
    raptor_->OnFrame(in);
    ++counters_work_.frames_received;
  }
  if (reset_requested_.exchange(false) && state_.load() == WriterState::kControlledStop) {
    raptor_->SetOperatorShutdownRequest(false);
    state_.store(WriterState::kWaitingForFirstCommand);
    stop_started_s_.store(-1.0);
  }
  RaptorCommand cmd;
  std::uint64_t seq = 0;
  {
    std::lock_guard<std::mutex> lock(slot_mutex_);
    cmd = slot_command_;
    seq = slot_seq_;
  }
  std::size_t sent = 0;
  const WriterState st = state_.load();
  if (st != WriterState::kControlledStop && seq != seen_seq_) {
    seen_seq_ = seq;
    raptor_->SetCommand(cmd);
    SendCycle(now_s);
    sent = raptor_->frames_per_cycle();
    last_fresh_ = cmd;
    last_fresh_s_ = now_s;
    state_.store(WriterState::kForwarding);
    ++counters_work_.fresh_cycles;
  } else if (st == WriterState::kForwarding && now_s - last_fresh_s_ > options_.command_timeout_s) {
    state_.store(WriterState::kControlledStop);
    stop_started_s_.store(now_s);
    raptor_->SetOperatorShutdownRequest(true);
    last_stop_cycle_s_ = now_s - options_.stop_period_s;  // send a stop cycle right now
  }
  if (state_.load() == WriterState::kControlledStop && now_s - last_stop_cycle_s_ >= options_.stop_period_s - 1e-9) {
    seen_seq_ = seq;  // commands arriving during the stop are ignored
    const double t_stop = now_s - stop_started_s_.load();
    const double b0 = std::max(last_fresh_.brake_front_kPa, 0.0);
    const double target = std::max(b0, options_.stop_brake_kPa);
    RaptorCommand stop = last_fresh_;
    stop.throttle_pct = 0.0;
    stop.brake_front_kPa = std::min(target, b0 + options_.stop_brake_rate_kPa_per_s * t_stop);
    const double r0 = std::max(last_fresh_.brake_rear_kPa, 0.0);
    stop.brake_rear_kPa = std::min(std::max(r0, options_.stop_brake_kPa), r0 + options_.stop_brake_rate_kPa_per_s * t_stop);
    raptor_->SetCommand(stop);
    SendCycle(now_s);
    sent = raptor_->frames_per_cycle();
    last_stop_cycle_s_ = now_s;
    ++counters_work_.stop_cycles;
  }
  {
    std::lock_guard<std::mutex> lock(report_mutex_);
    report_copy_ = raptor_->report();
    counters_ = counters_work_;
  }
  return sent;
}

RaptorReport CanWriter::LatestReport() const noexcept {
  std::lock_guard<std::mutex> lock(report_mutex_);
  return report_copy_;
}

CanWriterCounters CanWriter::counters() const noexcept {
  std::lock_guard<std::mutex> lock(report_mutex_);
  return counters_;
}

void CanWriter::Start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    while (running_.load()) {
      double wait_s = options_.stop_period_s;
      {
        std::unique_lock<std::mutex> lock(slot_mutex_);
        const std::uint64_t seen = seen_seq_;
        slot_cv_.wait_for(lock, std::chrono::duration<double>(wait_s),
                          [&] { return slot_seq_ != seen || !running_.load(); });
      }
      if (!running_.load()) break;
      Poll(clock_());
    }
  });
}

void CanWriter::Stop() {
  if (!running_.exchange(false)) return;
  slot_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

}  // namespace chicane::actuation
