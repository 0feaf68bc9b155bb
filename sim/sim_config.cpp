#include "sim/sim_config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "models/vehicle_params.h"

namespace chicane::sim {

namespace {

[[noreturn]] void Fail(const std::string& origin, const YAML::Node& node, const std::string& key,
                       const std::string& why) {
  std::ostringstream s;
  s << origin;
  if (node && node.Mark().line >= 0) s << ":" << node.Mark().line + 1;
  s << ": key '" << key << "': " << why;
  throw std::runtime_error(s.str());
}

/// A mapping node that remembers its dotted path, checks its keys and reads numbers in range.
class Section {
 public:
  Section(const std::string& origin, const YAML::Node& node, std::string path, const std::set<std::string>& keys)
      : origin_(origin), node_(node), path_(std::move(path)) {
    if (!node_ || !node_.IsMap()) Fail(origin_, node_, path_.empty() ? "(top level)" : path_, "must be a mapping");
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (keys.count(k) == 0) Fail(origin_, kv.first, Full(k), "unknown key");
    }
    for (const std::string& k : keys)
      if (!node_[k]) Fail(origin_, node_, Full(k), "missing");
  }
  std::string Full(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  YAML::Node operator[](const std::string& key) const { return node_[key]; }
  Section Sub(const std::string& key, const std::set<std::string>& keys) const {
    return Section(origin_, node_[key], Full(key), keys);
  }

  double Number(const std::string& key, double lo, double hi) const {
    const YAML::Node n = node_[key];
    if (!n.IsScalar()) Fail(origin_, n, Full(key), "must be a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      Fail(origin_, n, Full(key), "'" + n.Scalar() + "' is not a number");
    }
    if (!(std::isfinite(v) && v >= lo && v <= hi)) {
      std::ostringstream r;
      r << "value " << n.Scalar() << " outside [" << lo << ", " << hi << "]";
      Fail(origin_, n, Full(key), r.str());
    }
    return v;
  }
  std::string Text(const std::string& key) const {
    const YAML::Node n = node_[key];
    if (!n.IsScalar()) Fail(origin_, n, Full(key), "must be a string");
    return n.Scalar();
  }
  const std::string& origin() const { return origin_; }

 private:
  const std::string& origin_;
  YAML::Node node_;
  std::string path_;
};

}  // namespace

bool SimConfig::IsValid(std::string* error) const {
  if (!(std::isfinite(controller_rate_hz) && controller_rate_hz >= 1.0 && controller_rate_hz <= 1000.0)) {
    if (error) *error = "controller_rate_hz: outside [1, 1000]";
    return false;
  }
  std::string e;
  if (!plant.IsValid(&e)) {
    if (error) *error = e;
    return false;
  }
  return true;
}

SimConfig LoadSimConfigFromString(const std::string& yaml_text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    std::ostringstream s;
    s << origin << ":" << e.mark.line + 1 << ": YAML syntax error: " << e.msg;
    throw std::runtime_error(s.str());
  }
  SimConfig c;
  c.source_file = origin;
  const Section top(origin, root, "", {"controller_rate_hz", "integrator", "dead_time", "sensors"});
  c.controller_rate_hz = top.Number("controller_rate_hz", 1.0, 1000.0);
  PlantOptions& p = c.plant;
  p.min_command_period_s = 1.0 / c.controller_rate_hz;

  const Section integ = top.Sub("integrator", {"type", "rtol", "atol", "max_steps_per_interval", "max_step_s", "rk4_step_s", "erk_table"});
  const std::string type = integ.Text("type");
  if (!ParseIntegratorType(type, &p.integrator.type))
    Fail(origin, integ["type"], integ.Full("type"), "'" + type + "' is not one of arkode, cvode, rk4");
  p.integrator.rtol = integ.Number("rtol", 1e-12, 1e-2);
  p.integrator.atol = integ.Number("atol", 1e-14, 1.0);
  const double max_steps = integ.Number("max_steps_per_interval", 10.0, 1e7);
  if (max_steps != std::floor(max_steps))
    Fail(origin, integ["max_steps_per_interval"], integ.Full("max_steps_per_interval"), "must be an integer");
  p.integrator.max_steps_per_interval = static_cast<long>(max_steps);
  p.integrator.max_step_s = integ.Number("max_step_s", 0.0, 10.0);
  p.integrator.rk4_step_s = integ.Number("rk4_step_s", 1e-6, 1.0);
  p.integrator.erk_table = integ.Text("erk_table");
  if (!p.integrator.IsValid(nullptr))
    Fail(origin, integ["erk_table"], integ.Full("erk_table"), "must name an ARKODE_* explicit table");

  const Section dead = top.Sub("dead_time", {"steering_s", "brake_s"});
  p.steering_dead_time_s = dead.Number("steering_s", 0.0, 1.0);
  p.brake_dead_time_s = dead.Number("brake_s", 0.0, 1.0);

  const Section sensors = top.Sub("sensors", {"seed", "gnss", "imu", "wheel_speed", "steering", "engine"});
  const double seed = sensors.Number("seed", 0.0, 9007199254740992.0);  // exact in a double
  if (seed != std::floor(seed)) Fail(origin, sensors["seed"], sensors.Full("seed"), "must be an integer");
  p.seed = static_cast<std::uint64_t>(seed);
  const Section gnss = sensors.Sub("gnss", {"rate_hz", "position_sigma_m", "yaw_sigma_rad"});
  p.gnss.rate_hz = gnss.Number("rate_hz", 0.0, 1000.0);
  p.gnss.position_sigma_m = gnss.Number("position_sigma_m", 0.0, 100.0);
  p.gnss.yaw_sigma_rad = gnss.Number("yaw_sigma_rad", 0.0, 1.0);
  const Section imu = sensors.Sub("imu", {"rate_hz", "yaw_rate_sigma_radps", "specific_force_sigma_mps2"});
  p.imu.rate_hz = imu.Number("rate_hz", 0.0, 1000.0);
  p.imu.yaw_rate_sigma_radps = imu.Number("yaw_rate_sigma_radps", 0.0, 1.0);
  p.imu.specific_force_sigma_mps2 = imu.Number("specific_force_sigma_mps2", 0.0, 100.0);
  const Section wheel = sensors.Sub("wheel_speed", {"rate_hz", "sigma_mps"});
  p.wheel_speed.rate_hz = wheel.Number("rate_hz", 0.0, 1000.0);
  p.wheel_speed.sigma_mps = wheel.Number("sigma_mps", 0.0, 100.0);
  const Section steer = sensors.Sub("steering", {"rate_hz", "sigma_rad"});
  p.steering_sensor.rate_hz = steer.Number("rate_hz", 0.0, 1000.0);
  p.steering_sensor.sigma_rad = steer.Number("sigma_rad", 0.0, 1.0);
  const Section engine = sensors.Sub("engine", {"rate_hz", "speed_sigma_rpm"});
  p.engine_sensor.rate_hz = engine.Number("rate_hz", 0.0, 1000.0);
  p.engine_sensor.speed_sigma_rpm = engine.Number("speed_sigma_rpm", 0.0, 1000.0);

  std::string error;
  if (!c.IsValid(&error)) throw std::runtime_error(origin + ": " + error);
  return c;
}

SimConfig LoadSimConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the simulator file");
  std::stringstream s;
  s << in.rdbuf();
  return LoadSimConfigFromString(s.str(), path);
}

std::string DefaultSimConfigFile() { return models::SourceDir() + "/config/sim.yaml"; }

}  // namespace chicane::sim
