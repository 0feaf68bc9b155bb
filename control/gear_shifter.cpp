#include "control/gear_shifter.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chicane::control {

bool GearShiftOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (upshift_rpm.empty() || upshift_rpm.size() > 15) return fail("upshift_rpm: needs 1 to 15 entries");
  if (downshift_rpm.size() != upshift_rpm.size())
    return fail("downshift_rpm: needs as many entries as upshift_rpm (one per gear above first)");
  for (std::size_t i = 0; i < upshift_rpm.size(); ++i) {
    if (!std::isfinite(upshift_rpm[i]) || upshift_rpm[i] <= 0.0 || upshift_rpm[i] > 30000.0)
      return fail("upshift_rpm: entries must be in (0, 30000]");
    if (!std::isfinite(downshift_rpm[i]) || downshift_rpm[i] <= 0.0 || downshift_rpm[i] > 30000.0)
      return fail("downshift_rpm: entries must be in (0, 30000]");
    if (!(downshift_rpm[i] < upshift_rpm[i]))
      return fail("downshift_rpm: the threshold of gear g+1 must lie below the up-shift threshold of gear g");
  }
  if (!std::isfinite(shift_interval_s) || shift_interval_s < 0.0 || shift_interval_s > 10.0)
    return fail("shift_interval_s: outside [0, 10]");
  return true;
}

GearShifter::GearShifter(const GearShiftOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::runtime_error("GearShiftOptions: " + why);
}

int GearShifter::Step(double engine_speed_rpm, int reported_gear, double t_s) noexcept {
  const int n = options_.num_gears();
  if (!initialized_) {
    gear_ = std::clamp(reported_gear, 1, n);
    has_shifted_ = false;
    initialized_ = true;
  }
  if (!std::isfinite(engine_speed_rpm)) return gear_;
  if (has_shifted_ && t_s - t_last_shift_s_ < options_.shift_interval_s) return gear_;
  const auto g = static_cast<std::size_t>(gear_);
  if (gear_ < n && engine_speed_rpm > options_.upshift_rpm[g - 1]) {
    ++gear_;
  } else if (gear_ > 1 && engine_speed_rpm < options_.downshift_rpm[g - 2]) {
    --gear_;
  } else {
    return gear_;
  }
  t_last_shift_s_ = t_s;
  has_shifted_ = true;
  return gear_;
}

}  // namespace chicane::control
