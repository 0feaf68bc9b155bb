#pragma once
// Range checks for options structs' Validate() functions (not for YAML: common/yaml_validation.h
// checks file keys). Each returns false for a value outside its domain and, when `error` is given,
// writes "key: value outside [lo, hi]" (or "(lo, hi]" for an open lower bound).

#include <cmath>
#include <string>

namespace chicane::common {

/// True when `v` is finite and in [lo, hi] (or (lo, hi] when `lo_open`).
inline bool OptionInRange(double v, double lo, double hi, bool lo_open, const char* key, std::string* error) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
  if (!ok && error != nullptr) {
    *error = std::string(key) + ": " + std::to_string(v) + " outside " + (lo_open ? "(" : "[") + std::to_string(lo) +
             ", " + std::to_string(hi) + "]";
  }
  return ok;
}

/// True when `v` is in [lo, hi].
inline bool OptionIntInRange(int v, int lo, int hi, const char* key, std::string* error) {
  const bool ok = v >= lo && v <= hi;
  if (!ok && error != nullptr) {
    *error = std::string(key) + ": " + std::to_string(v) + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }
  return ok;
}

}  // namespace chicane::common
