#pragma once
// The mapping from typed Raptor commands and reports to DBC messages and signals, loaded from
// YAML (config/can/raptor_*.yaml), so that the V12, V14 and AV-24 CAN1 files all work without
// code changes. Setup code: LoadRaptorCanConfig throws std::runtime_error naming the file and key.
//
// File layout (every key optional unless marked required):
//   dbc_file: <path, relative to the YAML file>            (required)
//   counter_modulus: 8        # rolling counters count 0..modulus-1 and wrap
//   command_period_s: 0.01    # every command message and ct_report
//   report_period_s: 0.01     # reports (emulator side) unless the DBC gives a cycle time
//   heartbeat_message: ct_report
//   commands: { <field>: [message, signal], ... }   fields: see CommandField
//   reports:  { <field>: [message, signal], ... }   fields: see ReportField
//   counters: { <message>: <counter signal>, ... }  on commands and reports alike
//   flags: { track: {red: 1, orange: 2, yellow: 3, green: 4},
//            vehicle: {none: 1, black: 2, checkered: 4, purple: 8} }

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "actuation/dbc.h"

namespace chicane::actuation {

enum class CommandField : std::uint8_t {
  kBrakeFront_kPa,      // brake_front_kPa (required)
  kBrakeRear_kPa,       // brake_rear_kPa (only where the DBC splits the command)
  kThrottle_pct,        // throttle_pct (required)
  kSteeringWheel_deg,   // steering_wheel_angle_deg (required)
  kGear,                // gear (required)
  kCtState,             // ct_state (required)
  kVehicleFlagAck,      // vehicle_flag_ack
  kTrackFlagAck,        // track_flag_ack
  kVehicleNumber,       // vehicle_number
  kMarelliTrackFlagAck, // marelli_track_flag_ack
  kMarelliVehicleFlagAck,
  kMarelliSectorFlagAck,
  kCount
};
inline constexpr std::size_t kNumCommandFields = static_cast<std::size_t>(CommandField::kCount);

enum class ReportField : std::uint8_t {
  kWheelSpeedFL_kph, kWheelSpeedFR_kph, kWheelSpeedRL_kph, kWheelSpeedRR_kph,
  kBrakeFront_kPa, kBrakeRear_kPa,
  kThrottleFeedback_pct,
  kSteeringWheel_deg,
  kSysState,            // required
  kRaptorCounter,
  kBatteryVoltage_V, kSafetySwitch, kModeSwitch,
  kThrottlePosition_pct, kGear, kEngineSpeed_rpm, kVehicleSpeed_kph, kGearShiftStatus, kEngineState,
  kAdlinkHbLost, kRcLost, kSystemWarning, kSystemFailure,
  kTrackFlag, kVehicleFlag, kRoundTargetSpeed_mph,
  kMarelliTrackFlag, kMarelliVehicleFlag, kMarelliSectorFlag,
  kCount
};
inline constexpr std::size_t kNumReportFields = static_cast<std::size_t>(ReportField::kCount);

const char* YamlKey(CommandField f);
const char* YamlKey(ReportField f);

struct SignalRef {
  std::string message;
  std::string signal;
  bool set() const { return !message.empty(); }
};

struct FlagNumbering {
  int track_red = 1, track_orange = 2, track_yellow = 3, track_green = 4;
  int vehicle_none = 1, vehicle_black = 2, vehicle_checkered = 4, vehicle_purple = 8;
};

struct RaptorCanConfig {
  std::string source;  ///< the YAML file
  std::string dbc_path;
  Dbc dbc;
  std::uint64_t counter_modulus = 8;  ///< public controllers count 0..7 (the DBC range says 0..9)
  double command_period_s = 0.01;
  double report_period_s = 0.01;
  std::string heartbeat_message = "ct_report";
  std::array<SignalRef, kNumCommandFields> commands;
  std::array<SignalRef, kNumReportFields> reports;
  std::map<std::string, std::string> counters;  ///< message -> its rolling-counter signal
  FlagNumbering flags;

  const SignalRef& command(CommandField f) const { return commands[static_cast<std::size_t>(f)]; }
  const SignalRef& report(ReportField f) const { return reports[static_cast<std::size_t>(f)]; }
  /// Checks every reference against the DBC. Returns false with a message naming the key.
  bool IsValid(std::string* error) const;
};

/// Loads and validates a mapping file (and the DBC it names). Throws std::runtime_error with the
/// file, line and key on any unknown key, missing required key or reference the DBC lacks.
RaptorCanConfig LoadRaptorCanConfig(const std::string& yaml_path);

}  // namespace chicane::actuation
