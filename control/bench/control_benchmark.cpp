// Control benchmarks (Google Benchmark; run by hand, never by ctest), single core:
//  - ClosedLoopThreeLapsIms: three laps of IMS at 50 m/s with the paper's baseline, the whole
//    closed loop (plant with sensors, planner, supervisor, controller, metrics), direct or through
//    the CAN path (Raptor interface, frames, Raptor emulator at 100 Hz), with and without the 100 Hz
//    log; counters: real_time_factor (simulated s per wall s; real_time_factor_cpu per
//    process CPU s, which a loaded shared machine does not inflate) and the controller's own step
//    time p50/p99 in microseconds, measured inside the run;
//  - BaselineStep: one BaselineController::Step on a 51-point local path (the planner's 2.5 s in
//    0.05 s steps) in a turn;
//  - SupervisorStep: one Supervisor::Step (nominal: live path; stop: its own path built from the
//    raceline around the car), controller included.
// Each reports median, mean, stddev and p99 over repetitions.
//   build/<dir>/bench/control_benchmark [--benchmark_filter=ClosedLoop]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "control/baseline_controller.h"
#include "control/controller_config.h"
#include "control/supervisor.h"
#include "control/supervisor_config.h"
#include "sim/closed_loop.h"

namespace {

using namespace chicane;

double P99(const std::vector<double>& v) {
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  return s[static_cast<std::size_t>(0.99 * static_cast<double>(s.size() - 1))];
}

const sim::ClosedLoopSetup& Setup() {
  static const sim::ClosedLoopSetup s = sim::LoadClosedLoopSetup({});
  return s;
}

void ClosedLoopThreeLapsIms(benchmark::State& state) {
  const bool with_log = state.range(0) != 0;
  sim::ClosedLoopOptions o;
  o.laps = 3;
  o.v_max_mps = 50.0;
  o.record_log = with_log;
  o.actuation = state.range(1) != 0 ? sim::ActuationPath::kRaptor : sim::ActuationPath::kDirect;
  o.supervisor = control::LoadSupervisorOptions(control::DefaultSupervisorFile());
  auto controller = control::LoadController("pp");
  std::vector<sim::LogRow> log;
  double sim_s = 0.0, wall_s = 0.0, cpu_s = 0.0, p50 = 0.0, p99 = 0.0;
  for (auto _ : state) {
    const sim::ClosedLoopSummary s = sim::RunClosedLoop(Setup(), controller.get(), o, with_log ? &log : nullptr);
    if (s.status != "ok") state.SkipWithError(s.message.c_str());
    sim_s += s.sim_time_s;
    wall_s += s.wall_time_s;
    cpu_s += s.cpu_time_s;
    p50 = s.controller_time_p50_ms * 1e3;
    p99 = s.controller_time_p99_ms * 1e3;
  }
  state.counters["real_time_factor"] = sim_s / wall_s;
  state.counters["real_time_factor_cpu"] = sim_s / cpu_s;  // the machine is shared: CPU time excludes others' load
  state.counters["controller_p50_us"] = p50;
  state.counters["controller_p99_us"] = p99;
}
// Args: {log on, CAN path (Raptor interface + emulator) on}.
BENCHMARK(ClosedLoopThreeLapsIms)->Args({0, 0})->Args({0, 1})->Args({1, 1})->Iterations(1)->Repetitions(7)->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("p99", P99)->ReportAggregatesOnly(true);

/// A car on a 250 m left turn, tangent at the origin, path points every 2.5 m (50 m/s x 0.05 s).
planning::LocalPath TurnPath() {
  planning::LocalPath p;
  p.size = 51;
  p.status = planning::PathStatus::kOk;
  for (int i = 0; i < p.size; ++i) {
    const double phi = 2.5 * i / 250.0;
    planning::PathPoint& q = p.points[static_cast<std::size_t>(i)];
    q.x_m = q.x_world_m = 250.0 * std::sin(phi);
    q.y_m = q.y_world_m = 250.0 * (1.0 - std::cos(phi));
    q.psi_rad = q.psi_world_rad = phi;
    q.kappa_radpm = 1.0 / 250.0;
    q.v_ref_mps = 51.0;
    q.s_m = 2.5 * i;
  }
  return p;
}

estimation::StateEstimate Car() {
  estimation::StateEstimate e;
  e.valid = true;
  e.vx_mps = 50.0;
  e.yaw_rate_radps = 0.2;
  e.engine_speed_rpm = 4400.0;
  e.gear = 5;
  return e;
}

void BaselineStep(benchmark::State& state) {
  control::BaselineController c(control::LoadBaselineControllerOptions(control::ResolveControllerFile("pp")));
  const planning::LocalPath path = TurnPath();
  estimation::StateEstimate e = Car();
  control::Command cmd;
  double t = 0.0;
  for (auto _ : state) {
    t += 0.02;
    e.vx_mps = 50.0 + 0.1 * std::sin(t);  // keep the PID's branch moving
    benchmark::DoNotOptimize(c.Step(e, path, t, &cmd));
    benchmark::DoNotOptimize(cmd);
  }
}
BENCHMARK(BaselineStep)->Repetitions(7)->Unit(benchmark::kNanosecond)->ComputeStatistics("p99", P99)
    ->ReportAggregatesOnly(true);

void SupervisorStep(benchmark::State& state) {
  const bool stop = state.range(0) != 0;
  control::BaselineController c(control::LoadBaselineControllerOptions(control::ResolveControllerFile("pp")));
  control::Supervisor sup(control::LoadSupervisorOptions(control::DefaultSupervisorFile()));
  std::vector<planning::PathPoint> global;
  for (const planning::RacelinePoint& p : Setup().raceline.points) {
    planning::PathPoint q;
    q.x_world_m = p.x_m;
    q.y_world_m = p.y_m;
    q.psi_world_rad = p.psi_rad;
    q.kappa_radpm = p.kappa_radpm;
    q.v_ref_mps = std::min(p.v_ref_mps, 50.0);
    q.s_m = p.s_m;
    global.push_back(q);
  }
  sup.SetGlobalPath(global, true);
  const planning::LocalPath path = TurnPath();
  estimation::StateEstimate e = Car();
  const planning::RacelinePoint& p0 = Setup().raceline.points[100];
  e.x_m = p0.x_m;
  e.y_m = p0.y_m;
  e.psi_rad = p0.psi_rad;
  control::SupervisorInput in;
  control::Command cmd;
  double t = 0.0;
  for (auto _ : state) {
    t += 0.02;
    in.t_s = t;
    in.localization_t_s = stop ? 0.0 : t;  // stop: localization lost, stop path around the car
    in.path_t_s = in.joystick_t_s = t;
    benchmark::DoNotOptimize(sup.Step(in, e, path, &c, &cmd));
  }
}
BENCHMARK(SupervisorStep)->Arg(0)->Arg(1)->Repetitions(7)->Unit(benchmark::kNanosecond)
    ->ComputeStatistics("p99", P99)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
