// Benchmarks: the offline raceline on IMS (load, minimum-curvature QPs, speed profile) and one
// online planner cycle (projection, path, transform). Per-call times are collected to report the
// median and the 99th percentile, not only the mean.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "models/vehicle_params.h"
#include "planning/online_planner.h"
#include "planning/raceline.h"
#include "planning/track.h"

namespace {

using chicane::planning::LocalPath;
using chicane::planning::OnlinePlanner;
using chicane::planning::PlannerInput;
using chicane::planning::Raceline;

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

void BM_ImsRaceline(benchmark::State& state) {
  const auto params = chicane::models::LoadVehicleParams(chicane::models::DefaultVehicleFile());
  chicane::planning::RacelineGenerationOptions o;
  o.turn_bank_rad = chicane::planning::kImsTurnBankRad;
  std::vector<double> times;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto track = chicane::planning::LoadCentreLineCsv(chicane::planning::DefaultTrackFile());
    auto res = chicane::planning::GenerateRaceline(track, params, o);
    benchmark::DoNotOptimize(res.speed.lap_time_s);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  state.counters["p50_ms"] = 1e3 * Percentile(times, 0.5);
  state.counters["p99_ms"] = 1e3 * Percentile(times, 0.99);
}
BENCHMARK(BM_ImsRaceline)->Unit(benchmark::kMillisecond)->Iterations(20);

void BM_PlannerCycle(benchmark::State& state) {
  const auto params = chicane::models::LoadVehicleParams(chicane::models::DefaultVehicleFile());
  const Raceline line = chicane::planning::LoadRacelineCsv(chicane::planning::DefaultRacelineFile());
  OnlinePlanner planner({line}, params);
  LocalPath path;
  const auto& sp = planner.spline(0);
  // Precomputed poses along the line (0.3 m to the left), one per 20 ms at 80 m/s.
  std::vector<PlannerInput> inputs;
  for (int k = 0; k < 5000; ++k) {
    int seg = -1;
    const auto s = sp.Evaluate(1.6 * k, &seg);
    PlannerInput in;
    in.now_s = in.pose.t_s = in.race_control.t_s = 0.02 * k;
    in.pose.valid = true;
    in.pose.x_m = s.x_m - 0.3 * std::sin(s.psi_rad);
    in.pose.y_m = s.y_m + 0.3 * std::cos(s.psi_rad);
    in.pose.psi_rad = s.psi_rad + 0.01;
    in.pose.v_mps = 80.0;
    inputs.push_back(in);
  }
  std::vector<double> times;
  times.reserve(1u << 22);
  std::size_t k = 0;
  for (auto _ : state) {
    PlannerInput in = inputs[k % inputs.size()];
    const double lap = 0.02 * static_cast<double>(inputs.size());
    const double shift = lap * static_cast<double>(k / inputs.size());
    in.now_s += shift;
    in.pose.t_s += shift;
    in.race_control.t_s += shift;
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(planner.Step(in, &path));
    const auto t1 = std::chrono::steady_clock::now();
    if (times.size() < times.capacity()) times.push_back(std::chrono::duration<double>(t1 - t0).count());
    benchmark::ClobberMemory();
    ++k;
  }
  state.counters["p50_us"] = 1e6 * Percentile(times, 0.5);
  state.counters["p99_us"] = 1e6 * Percentile(times, 0.99);
}
BENCHMARK(BM_PlannerCycle)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
