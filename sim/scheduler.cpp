#include "sim/scheduler.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace chicane::sim {

namespace {
std::int64_t ToNs(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }
}  // namespace

int Scheduler::Add(const std::string& name, double period_s, Task task, double phase_s) {
  if (!(std::isfinite(period_s) && period_s >= 1e-6 && period_s <= 1e4))
    throw std::runtime_error("sim::Scheduler: task '" + name + "': period_s outside [1e-6, 1e4]");
  if (!(std::isfinite(phase_s) && phase_s >= 0.0 && phase_s <= 1e6))
    throw std::runtime_error("sim::Scheduler: task '" + name + "': phase_s outside [0, 1e6]");
  if (!task) throw std::runtime_error("sim::Scheduler: task '" + name + "' is empty");
  Entry e{name, ToNs(period_s), ToNs(phase_s), t0_ns_ + ToNs(phase_s), std::move(task)};
  tasks_.push_back(std::move(e));
  return static_cast<int>(tasks_.size()) - 1;
}

void Scheduler::Reset(double t0_s) noexcept {
  t0_ns_ = now_ns_ = ToNs(t0_s);
  for (Entry& e : tasks_) e.next_ns = t0_ns_ + e.phase_ns;
}

Scheduler::RunSummary Scheduler::RunUntil(double t_end_s) noexcept {
  RunSummary summary;
  const std::int64_t end_ns = ToNs(t_end_s);
  for (;;) {
    std::int64_t next = std::numeric_limits<std::int64_t>::max();
    for (const Entry& e : tasks_) next = e.next_ns < next ? e.next_ns : next;
    if (next > end_ns) break;
    if (advance_ && !advance_(static_cast<double>(next) * 1e-9)) {
      now_ns_ = next;
      summary.reason = StopReason::kAdvanceStopped;
      summary.stopped_by = "advance";
      summary.t_s = time_s();
      return summary;
    }
    now_ns_ = next;
    ++summary.events;
    const double t = time_s();
    for (Entry& e : tasks_) {
      if (e.next_ns != next) continue;
      e.next_ns += e.period_ns;
      if (!e.task(t)) {
        summary.reason = StopReason::kTaskStopped;
        summary.stopped_by = e.name.c_str();
        summary.t_s = t;
        return summary;
      }
    }
  }
  if (end_ns > now_ns_) {
    if (advance_ && !advance_(t_end_s)) {
      summary.reason = StopReason::kAdvanceStopped;
      summary.stopped_by = "advance";
    }
    now_ns_ = end_ns;
  }
  summary.t_s = time_s();
  return summary;
}

}  // namespace chicane::sim
