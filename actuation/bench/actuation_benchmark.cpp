// Benchmarks of the actuation layer: one 100 Hz cycle of the Raptor link (all commands encoded,
// all reports decoded, on the autonomy side), the raw codec over every command and report message,
// DBC parsing of V14 and candump formatting. Run: build/<dir>/bench/actuation_benchmark
// (see docs/notes/issue-7.md for the numbers and how they were taken).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "actuation/candump_log.h"
#include "actuation/dbc.h"
#include "actuation/dbc_codec.h"
#include "actuation/raptor_config.h"
#include "actuation/raptor_interface.h"

namespace {

using namespace chicane::actuation;

std::string Repo(const std::string& rel) { return std::string(CHICANE_SOURCE_DIR) + "/" + rel; }

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The report frames of one cycle, as the Raptor would send them (built by name, outside timing).
std::vector<CanFrame> ReportFrames(const RaptorCanConfig& c) {
  DbcCodec codec(c.dbc);
  std::vector<CanFrame> out;
  out.push_back(codec.Encode("wheel_speed_report", {{"wheel_speed_FL", 180.1}, {"wheel_speed_FR", 180.3}, {"wheel_speed_RL", 181.0}, {"wheel_speed_RR", 181.2}}, nullptr));
  out.push_back(codec.Encode("brake_pressure_report", {{"brake_pressure_fdbk_front", 400}, {"brake_pressure_fdbk_rear", 380}}, nullptr));
  out.push_back(codec.Encode("accelerator_report", {{"acc_pedal_fdbk", 30.0}}, nullptr));
  out.push_back(codec.Encode("steering_report", {{"steering_motor_ang_avg_fdbk", 12.5}}, nullptr));
  out.push_back(codec.Encode("misc_report", {{"sys_state", 9}, {"battery_voltage", 13.8}}, nullptr));
  out.push_back(codec.Encode("pt_report_1", {{"engine_speed_rpm", 5860}, {"current_gear", 4}, {"vehicle_speed_kmph", 180.0}}, nullptr));
  out.push_back(codec.Encode("diagnostic_report", {}, nullptr));
  out.push_back(codec.Encode("base_to_car_summary", {{"track_flag", 4}, {"veh_flag", 1}, {"round_target_speed", 120}}, nullptr));
  out.push_back(codec.Encode("marelli_report_1", {{"marelli_track_flag", 1}}, nullptr));
  return out;
}

struct Fixture {
  Fixture()
      : config(LoadRaptorCanConfig(Repo("config/can/raptor_v14.yaml"))),
        raptor(config, Options()),
        reports(ReportFrames(config)),
        frames(raptor.frames_per_cycle()) {}
  static RaptorInterfaceOptions Options() {
    RaptorInterfaceOptions o;
    o.steering_ratio = 15.0;
    return o;
  }
  RaptorCanConfig config;
  RaptorInterface raptor;
  std::vector<CanFrame> reports;
  std::vector<CanFrame> frames;
};

// One 100 Hz cycle on the autonomy side: 9 report frames decoded, the command set, 6 command frames
// (brake, accelerator, steering, gear, ct_report, ct_report_2) encoded with their counters.
void BM_RaptorCycle(benchmark::State& state) {
  Fixture f;
  double t = 0.0;
  RaptorCommand cmd{0.05, 30.0, 0.0, 0.0, 4};
  for (auto _ : state) {
    for (const auto& r : f.reports) f.raptor.OnFrame(r);
    cmd.steering_road_wheel_rad = -cmd.steering_road_wheel_rad;
    f.raptor.SetCommand(cmd);
    const CycleResult res = f.raptor.EncodeCycle(t, f.frames);
    benchmark::DoNotOptimize(res);
    benchmark::DoNotOptimize(f.frames.data());
    t += 0.01;
  }
  state.counters["frames_per_cycle"] = static_cast<double>(f.reports.size() + f.frames.size());
}
BENCHMARK(BM_RaptorCycle);

// The same cycle timed one by one, for the distribution: p50 and p99 in ns.
void BM_RaptorCycleLatency(benchmark::State& state) {
  Fixture f;
  constexpr int kCycles = 20000;
  std::vector<double> ns(kCycles);
  double t = 0.0;
  RaptorCommand cmd{0.05, 30.0, 0.0, 0.0, 4};
  for (auto _ : state) {
    for (int i = 0; i < kCycles; ++i) {
      const auto a = std::chrono::steady_clock::now();
      for (const auto& r : f.reports) f.raptor.OnFrame(r);
      cmd.steering_road_wheel_rad = -cmd.steering_road_wheel_rad;
      f.raptor.SetCommand(cmd);
      benchmark::DoNotOptimize(f.raptor.EncodeCycle(t, f.frames));
      const auto b = std::chrono::steady_clock::now();
      ns[static_cast<std::size_t>(i)] = std::chrono::duration<double, std::nano>(b - a).count();
      t += 0.01;
    }
  }
  std::sort(ns.begin(), ns.end());
  state.counters["p50_ns"] = ns[kCycles / 2];
  state.counters["p99_ns"] = ns[kCycles * 99 / 100];
  state.counters["max_ns"] = ns.back();
}
BENCHMARK(BM_RaptorCycleLatency)->Iterations(1)->Unit(benchmark::kMillisecond);

// The raw codec: every command and report message of the mapping encoded and decoded once.
void BM_CodecCommandsAndReports(benchmark::State& state) {
  const RaptorCanConfig c = LoadRaptorCanConfig(Repo("config/can/raptor_v14.yaml"));
  std::vector<std::string> names = MessagesOf(c.commands);
  for (const auto& n : MessagesOf(c.reports)) names.push_back(n);
  std::vector<MessageCodec> codecs;
  for (const auto& n : names) codecs.emplace_back(*c.dbc.FindMessage(n));
  std::vector<std::vector<double>> values;
  std::vector<SignalValue> decoded(64);
  for (const auto& m : codecs) values.emplace_back(m.signal_count(), 1.0);
  CanFrame frame;
  std::size_t signals = 0;
  for (const auto& m : codecs) signals += m.signal_count();
  for (auto _ : state) {
    for (std::size_t i = 0; i < codecs.size(); ++i) {
      codecs[i].Encode(values[i], &frame, {});
      benchmark::DoNotOptimize(codecs[i].Decode(frame, decoded));
    }
  }
  state.counters["messages"] = static_cast<double>(codecs.size());
  state.counters["signals"] = static_cast<double>(signals);
}
BENCHMARK(BM_CodecCommandsAndReports);

void BM_ParseDbcV14(benchmark::State& state) {
  const std::string text = Slurp(Repo("data/dbc/CAN1-INDY-V14.dbc"));
  for (auto _ : state) {
    Dbc dbc = ParseDbc(text, "V14");
    benchmark::DoNotOptimize(dbc.messages.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_ParseDbcV14)->Unit(benchmark::kMicrosecond);

void BM_CandumpFormat(benchmark::State& state) {
  CanFrame f;
  f.t_s = 1765584000.123456;
  f.id = 0x578;
  f.len = 8;
  char buf[96];
  for (auto _ : state) benchmark::DoNotOptimize(FormatCandumpLine(f, "can0", buf, sizeof buf));
}
BENCHMARK(BM_CandumpFormat);

}  // namespace

BENCHMARK_MAIN();
