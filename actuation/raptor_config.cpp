#include "actuation/raptor_config.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <limits>
#include <stdexcept>

#include "common/yaml_validation.h"

namespace chicane::actuation {

namespace {

constexpr std::array<const char*, kNumCommandFields> kCommandKeys = {
    "brake_front_kPa",        "brake_rear_kPa",     "throttle_pct",   "steering_wheel_angle_deg",
    "gear",                   "ct_state",           "vehicle_flag_ack", "track_flag_ack",
    "vehicle_number",         "marelli_track_flag_ack", "marelli_vehicle_flag_ack", "marelli_sector_flag_ack"};
constexpr std::array<CommandField, 5> kRequiredCommands = {CommandField::kBrakeFront_kPa, CommandField::kThrottle_pct,
                                                           CommandField::kSteeringWheel_deg, CommandField::kGear,
                                                           CommandField::kCtState};

constexpr std::array<const char*, kNumReportFields> kReportKeys = {
    "wheel_speed_FL_kph", "wheel_speed_FR_kph", "wheel_speed_RL_kph", "wheel_speed_RR_kph",
    "brake_front_kPa", "brake_rear_kPa", "throttle_feedback_pct", "steering_wheel_angle_deg",
    "sys_state", "raptor_rolling_counter", "battery_voltage_V", "safety_switch_state", "mode_switch_state",
    "throttle_position_pct", "gear", "engine_speed_rpm", "vehicle_speed_kph", "gear_shift_status", "engine_state",
    "adlink_hb_lost", "rc_lost", "sd_system_warning", "sd_system_failure",
    "track_flag", "vehicle_flag", "round_target_speed_mph",
    "marelli_track_flag", "marelli_vehicle_flag", "marelli_sector_flag"};

using common::FailAt;
using common::ReadString;

template <std::size_t N>
int FindKey(const std::array<const char*, N>& keys, const std::string& k) {
  for (std::size_t i = 0; i < N; ++i)
    if (k == keys[i]) return static_cast<int>(i);
  return -1;
}

SignalRef ReadRef(const std::string& file, const std::string& key, const YAML::Node& v) {
  if (v.IsNull()) return {};
  if (!v.IsSequence() || v.size() != 2) common::FailKey(file, v, key, "expected [message, signal] or null");
  return {ReadString(file, v[0], key + "[0]"), ReadString(file, v[1], key + "[1]")};
}

double PositiveDouble(const std::string& file, const YAML::Node& v, const std::string& key) {
  const double d = common::ReadNumber(file, v, key, std::numeric_limits<double>::lowest(),
                                      std::numeric_limits<double>::max());
  if (!(d > 0.0)) common::FailKey(file, v, key, "must be a positive number");
  return d;
}

int ReadInt(const std::string& file, const YAML::Node& v, const std::string& key) {
  return common::ReadInteger(file, v, key, std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
}

}  // namespace

const char* YamlKey(CommandField f) { return kCommandKeys[static_cast<std::size_t>(f)]; }
const char* YamlKey(ReportField f) { return kReportKeys[static_cast<std::size_t>(f)]; }

bool RaptorCanConfig::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  auto check = [&](const SignalRef& r, const std::string& key) -> bool {
    const DbcMessage* m = dbc.FindMessage(r.message);
    if (m == nullptr) return fail("key '" + key + "': DBC " + dbc_path + " has no message '" + r.message + "'");
    if (m->FindSignal(r.signal) == nullptr)
      return fail("key '" + key + "': message " + r.message + " has no signal '" + r.signal + "'");
    if (m->dlc > 8) return fail("key '" + key + "': message " + r.message + " is longer than 8 bytes");
    return true;
  };
  for (CommandField f : kRequiredCommands)
    if (!command(f).set()) return fail(std::string("commands: required key '") + YamlKey(f) + "' missing");
  if (!report(ReportField::kSysState).set()) return fail("reports: required key 'sys_state' missing");
  for (std::size_t i = 0; i < kNumCommandFields; ++i)
    if (commands[i].set() && !check(commands[i], std::string("commands.") + kCommandKeys[i])) return false;
  for (std::size_t i = 0; i < kNumReportFields; ++i)
    if (reports[i].set() && !check(reports[i], std::string("reports.") + kReportKeys[i])) return false;
  if (counter_modulus < 1) return fail("counter_modulus must be at least 1");
  for (const auto& [msg, sig] : counters) {
    if (!check({msg, sig}, "counters." + msg)) return false;
    const DbcSignal* s = dbc.FindMessage(msg)->FindSignal(sig);
    if (s->is_signed || (s->length_bits < 64 && counter_modulus > (std::uint64_t{1} << s->length_bits)))
      return fail("counters." + msg + ": counter_modulus " + std::to_string(counter_modulus) + " does not fit signal " + sig);
  }
  if (dbc.FindMessage(heartbeat_message) == nullptr)
    return fail("heartbeat_message: DBC has no message '" + heartbeat_message + "'");
  if (counters.count(heartbeat_message) == 0)
    return fail("counters: the heartbeat message " + heartbeat_message + " needs a counter");
  if (command(CommandField::kCtState).message != heartbeat_message)
    return fail("commands.ct_state must be carried by the heartbeat message " + heartbeat_message);
  return true;
}

RaptorCanConfig LoadRaptorCanConfig(const std::string& yaml_path) {
  const YAML::Node root = common::LoadYamlFile(yaml_path);
  if (!root.IsMap()) FailAt(yaml_path, root, "expected a mapping at the top level");
  RaptorCanConfig c;
  c.source = yaml_path;
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (key == "dbc_file") {
      const std::filesystem::path p = std::filesystem::path(yaml_path).parent_path() / ReadString(yaml_path, v, key);
      c.dbc_path = p.lexically_normal().string();
    } else if (key == "counter_modulus") {
      const int m = ReadInt(yaml_path, v, key);
      if (m < 1) FailAt(yaml_path, v, "counter_modulus must be at least 1");
      c.counter_modulus = static_cast<std::uint64_t>(m);
    } else if (key == "command_period_s") {
      c.command_period_s = PositiveDouble(yaml_path, v, key);
    } else if (key == "report_period_s") {
      c.report_period_s = PositiveDouble(yaml_path, v, key);
    } else if (key == "heartbeat_message") {
      c.heartbeat_message = ReadString(yaml_path, v, key);
    } else if (key == "commands" || key == "reports") {
      if (!v.IsMap()) FailAt(yaml_path, v, "'" + key + "' must be a mapping");
      for (const auto& f : v) {
        const std::string fk = f.first.as<std::string>();
        const int i = key == "commands" ? FindKey(kCommandKeys, fk) : FindKey(kReportKeys, fk);
        if (i < 0) FailAt(yaml_path, f.first, "unknown key '" + key + "." + fk + "'");
        const SignalRef r = ReadRef(yaml_path, key + "." + fk, f.second);
        if (key == "commands") {
          c.commands[static_cast<std::size_t>(i)] = r;
        } else {
          c.reports[static_cast<std::size_t>(i)] = r;
        }
      }
    } else if (key == "counters") {
      if (!v.IsMap()) FailAt(yaml_path, v, "'counters' must be a mapping message: signal");
      for (const auto& f : v) {
        const std::string message = ReadString(yaml_path, f.first, "counters");
        c.counters[message] = ReadString(yaml_path, f.second, "counters." + message);
      }
    } else if (key == "flags") {
      for (const auto& group : v) {
        const std::string g = group.first.as<std::string>();
        if (g != "track" && g != "vehicle") FailAt(yaml_path, group.first, "unknown key 'flags." + g + "'");
        for (const auto& f : group.second) {
          const std::string n = f.first.as<std::string>();
          const int value = ReadInt(yaml_path, f.second, "flags." + g + "." + n);
          int* target = nullptr;
          if (g == "track") {
            if (n == "red") target = &c.flags.track_red;
            if (n == "orange") target = &c.flags.track_orange;
            if (n == "yellow") target = &c.flags.track_yellow;
            if (n == "green") target = &c.flags.track_green;
          } else {
            if (n == "none") target = &c.flags.vehicle_none;
            if (n == "black") target = &c.flags.vehicle_black;
            if (n == "checkered") target = &c.flags.vehicle_checkered;
            if (n == "purple") target = &c.flags.vehicle_purple;
          }
          if (target == nullptr) FailAt(yaml_path, f.first, "unknown key 'flags." + g + "." + n + "'");
          *target = value;
        }
      }
    } else {
      FailAt(yaml_path, kv.first, "unknown key '" + key + "'");
    }
  }
  if (c.dbc_path.empty()) throw std::runtime_error(yaml_path + ": required key 'dbc_file' missing");
  c.dbc = LoadDbcFile(c.dbc_path);
  std::string error;
  if (!c.IsValid(&error)) throw std::runtime_error(yaml_path + ": " + error);
  return c;
}

}  // namespace chicane::actuation
