#pragma once
// The simulator's configuration file (config/sim.yaml): controller rate, integrator, dead times,
// sensor rates and noise. Units are in the keys; see the file for each value's source.

#include <string>

#include "sim/plant.h"

namespace chicane::sim {

struct SimConfig {
  /// Rate of the control loop whose commands the plant holds [Hz]. Domain [1, 1000]. The
  /// plant's min_command_period_s is 1 / controller_rate_hz.
  double controller_rate_hz = 50.0;
  PlantOptions plant;
  std::string source_file;  ///< where it was loaded from

  double controller_period_s() const { return 1.0 / controller_rate_hz; }
  bool IsValid(std::string* error) const;
};

/// Loads and validates a simulator file. Throws std::runtime_error naming the file, the line and
/// the key for a missing or unknown key, a non-numeric, non-finite or out-of-range value.
SimConfig LoadSimConfig(const std::string& path);
/// Same, from YAML text; `origin` names the source in messages.
SimConfig LoadSimConfigFromString(const std::string& yaml_text, const std::string& origin);

/// The repository's config/sim.yaml, compiled in as an absolute path.
std::string DefaultSimConfigFile();

}  // namespace chicane::sim
