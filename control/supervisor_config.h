#pragma once
// config/supervisor.yaml: the safety supervisor's thresholds and policies (units in keys).

#include <string>

#include "control/supervisor.h"

namespace chicane::control {

/// The repository's config/supervisor.yaml.
std::string DefaultSupervisorFile();
/// Throws std::runtime_error naming file, line and key for unknown keys and bad values.
SupervisorOptions LoadSupervisorOptions(const std::string& path);
SupervisorOptions SupervisorOptionsFromString(const std::string& yaml_text, const std::string& origin);
/// "controlled_stop" or "brake_hold_steering"; false otherwise.
bool ParseLocalizationLossPolicy(const std::string& text, LocalizationLossPolicy* out);

}  // namespace chicane::control
