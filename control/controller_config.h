#pragma once
// Controller files (config/controllers/*.yaml): one file per controller tuning, units in every
// key. `type` says which controller the file configures; `type: baseline` is the paper's stack
// (config/controllers/pp.yaml holds the paper's values). Loaders throw std::runtime_error naming
// file, line and key for unknown keys, wrong types and out-of-range values.

#include <memory>
#include <string>

#include "control/baseline_controller.h"
#include "control/controller.h"

namespace chicane::control {

/// A file path if it names an existing file, otherwise the repository's
/// config/controllers/<name>.yaml (e.g. "pp"). Throws if neither exists.
std::string ResolveControllerFile(const std::string& file_or_name);

/// The `type` key of a controller file ("baseline", ...).
std::string ReadControllerType(const std::string& path);

BaselineControllerOptions LoadBaselineControllerOptions(const std::string& path);
BaselineControllerOptions BaselineControllerOptionsFromString(const std::string& yaml_text, const std::string& origin);
/// A complete file that the loader accepts and that reproduces `o`.
std::string BaselineControllerOptionsToYaml(const BaselineControllerOptions& o);

/// Builds the controller a file (or name) describes. Throws for unknown types.
std::unique_ptr<Controller> LoadController(const std::string& file_or_name);

}  // namespace chicane::control
