#pragma once
// sim::Scheduler: runs components at their own rates in time order; the plant integrates between.
//
// Each component is a task with a period and a phase: it runs at t0 + phase + k * period. Time is
// counted in integer nanoseconds, so periods never drift and equal times compare equal (a period
// is rounded to the nearest nanosecond). At every event time the scheduler first calls the
// advance function (the plant integrates from the previous event to this time), then runs every
// task due at this time in the order they were added (add sensors before the controller that
// reads them). Outputs are held between runs (zero-order hold): each task writes its result into
// its own memory and other tasks read the latest value until it is overwritten.
//
// Set-up (Add, SetAdvance) allocates; RunUntil() allocates nothing and is deterministic: the same
// tasks give the same event sequence.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace chicane::sim {

class Scheduler {
 public:
  /// A task or the advance function returns false to stop the run (its reason is the task's).
  using Task = std::function<bool(double t_s)>;

  /// Registers a task running every period_s seconds from t0 + phase_s. Throws
  /// std::runtime_error if the period is not finite and in [1e-6, 1e4] s or the phase is
  /// negative. Returns the task's index.
  int Add(const std::string& name, double period_s, Task task, double phase_s = 0.0);
  /// The function that integrates the plant to the given absolute time [s].
  void SetAdvance(Task advance) { advance_ = std::move(advance); }

  /// Starts the clock at t0_s: every task's next run is t0 + phase.
  void Reset(double t0_s = 0.0) noexcept;

  enum class StopReason : std::uint8_t { kReachedEnd, kTaskStopped, kAdvanceStopped };
  struct RunSummary {
    StopReason reason = StopReason::kReachedEnd;
    double t_s = 0.0;             ///< time reached
    std::int64_t events = 0;      ///< distinct event times processed
    const char* stopped_by = "";  ///< name of the task that stopped the run, or "advance"
  };
  /// Processes every event time up to and including t_end_s, then advances the plant to t_end_s.
  /// Stops early when a task or the advance returns false.
  RunSummary RunUntil(double t_end_s) noexcept;

  double time_s() const { return static_cast<double>(now_ns_) * 1e-9; }
  int num_tasks() const { return static_cast<int>(tasks_.size()); }

 private:
  struct Entry {
    std::string name;
    std::int64_t period_ns;
    std::int64_t phase_ns;
    std::int64_t next_ns;
    Task task;
  };
  std::vector<Entry> tasks_;
  Task advance_;
  std::int64_t t0_ns_ = 0;
  std::int64_t now_ns_ = 0;
};

}  // namespace chicane::sim
