#include "planning/speed_profile.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "models/powertrain.h"
#include "models/single_track.h"
#include "models/tyre.h"
#include "planning/geometry.h"

namespace chicane::planning {
namespace {

/// Peak lateral force of one axle at axle load fz: D(Fz) Fz for Pacejka (the sine reaches 1 for
/// C > 1), mu_x Fz for the linear model, which has no peak of its own.
double PeakLateralForce(const models::AxleTyreParams& t, double fz_axle_N) {
  if (t.model == models::TyreModel::kLinear) return t.longitudinal_friction_coeff * fz_axle_N;
  return models::PacejkaPeakFactor(t, 0.5 * fz_axle_N) * fz_axle_N;
}

}  // namespace

bool SpeedProfileOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(limit_fraction > 0.0 && limit_fraction <= 1.0)) return fail("limit_fraction: outside (0, 1]");
  if (!(v_max_mps > 0.0)) return fail("v_max_mps: must be positive (infinity for no cap)");
  if (!(throttle_limit_pct > 0.0 && throttle_limit_pct <= 100.0)) return fail("throttle_limit_pct: outside (0, 100]");
  if (!std::isnan(brake_pressure_limit_kPa) && !(brake_pressure_limit_kPa > 0.0)) {
    return fail("brake_pressure_limit_kPa: must be positive (NaN for the vehicle's maximum)");
  }
  if (!(v_min_mps > 0.0 && v_min_mps <= 50.0)) return fail("v_min_mps: outside (0, 50]");
  if (!(v_search_max_mps > 0.0 && v_search_max_mps <= 500.0)) return fail("v_search_max_mps: outside (0, 500]");
  return true;
}

SpeedLimits::SpeedLimits(const models::VehicleParams& params, const SpeedProfileOptions& options)
    : params_(params), options_(options) {
  std::string err;
  if (!options_.IsValid(&err)) throw std::runtime_error("speed profile options: " + err);
  if (std::isnan(options_.brake_pressure_limit_kPa)) options_.brake_pressure_limit_kPa = params.brake_max_pressure_kPa;
  if (options_.brake_pressure_limit_kPa > params.brake_max_pressure_kPa) {
    throw std::runtime_error("speed profile options: brake_pressure_limit_kPa above the vehicle's brake_max_pressure_kPa");
  }
  brake_force_front_N_ =
      options_.brake_pressure_limit_kPa * params.brake_torque_gain_front_Nm_per_kPa / params.tyre_front.radius_m;
  brake_force_rear_N_ =
      options_.brake_pressure_limit_kPa * params.brake_torque_gain_rear_Nm_per_kPa / params.tyre_rear.radius_m;
}

double SpeedLimits::Resistance(double v_mps, double bank_rad) const {
  // The model's own drag and rolling resistance: evaluate it rolling straight in neutral.
  models::StateVector<double> x = models::StateVector<double>::Zero();
  x[models::kVx] = v_mps;
  models::Input<double> u;
  u.gear = 0;
  models::Road<double> road;
  road.bank_rad = bank_rad;
  models::StateVector<double> xdot;
  models::ModelOutputs<double> out;
  models::ComputeStateDerivative(params_, x, u, road, &xdot, &out);
  return out.drag_force_N + out.rolling_resistance_N;
}

void SpeedLimits::LongitudinalCapacity(double v, double ax, double kappa, double bank, double* front_N,
                                       double* rear_N, bool* lateral_ok) const {
  const models::VehicleParams& p = params_;
  const double frac = options_.limit_fraction;
  double fz_f = 0.0, fz_r = 0.0;
  models::ComputeNormalLoads(p, v, ax, bank, &fz_f, &fz_r);
  const double L = p.wheelbase_m();
  const double fy = p.mass_kg * (v * v * kappa - p.gravity_mps2 * std::sin(bank));
  const double use_f = std::abs(fy * p.cg_to_rear_axle_m / L) / (frac * PeakLateralForce(p.tyre_front, fz_f));
  const double use_r = std::abs(fy * p.cg_to_front_axle_m / L) / (frac * PeakLateralForce(p.tyre_rear, fz_r));
  *lateral_ok = use_f <= 1.0 && use_r <= 1.0;
  *front_N = frac * p.tyre_front.longitudinal_friction_coeff * fz_f * std::sqrt(std::max(0.0, 1.0 - use_f * use_f));
  *rear_N = frac * p.tyre_rear.longitudinal_friction_coeff * fz_r * std::sqrt(std::max(0.0, 1.0 - use_r * use_r));
}

double SpeedLimits::MaxCorneringSpeed(double kappa_radpm, double bank_rad) const {
  double cf = 0.0, cr = 0.0;
  bool ok = false;
  double hi = options_.v_search_max_mps;
  LongitudinalCapacity(hi, 0.0, kappa_radpm, bank_rad, &cf, &cr, &ok);
  if (ok) return hi;
  double lo = 0.0;
  LongitudinalCapacity(lo, 0.0, kappa_radpm, bank_rad, &cf, &cr, &ok);
  if (!ok) return options_.v_min_mps;  // a bank too steep to stand on: nothing sensible is possible
  for (int it = 0; it < 60 && hi - lo > 1e-6; ++it) {
    const double mid = 0.5 * (lo + hi);
    LongitudinalCapacity(mid, 0.0, kappa_radpm, bank_rad, &cf, &cr, &ok);
    (ok ? lo : hi) = mid;
  }
  return std::max(lo, options_.v_min_mps);
}

double SpeedLimits::MaxAcceleration(double v, double kappa, double bank) const {
  const models::VehicleParams& p = params_;
  const double drive = options_.limit_fraction * models::MaxDriveForce(p, v, options_.throttle_limit_pct);
  const double resist = Resistance(v, bank);
  double ax = 0.0;
  for (int it = 0; it < 4; ++it) {  // load transfer depends on ax: a few fixed-point steps
    double cf = 0.0, cr = 0.0;
    bool ok = false;
    LongitudinalCapacity(v, std::max(ax, 0.0), kappa, bank, &cf, &cr, &ok);
    ax = (std::min(drive, cr) - resist) / p.mass_kg;
  }
  return ax;
}

double SpeedLimits::MaxDeceleration(double v, double kappa, double bank) const {
  const models::VehicleParams& p = params_;
  const double frac = options_.limit_fraction;
  const double resist = Resistance(v, bank);
  double decel = 0.0;
  for (int it = 0; it < 4; ++it) {
    double cf = 0.0, cr = 0.0;
    bool ok = false;
    LongitudinalCapacity(v, -decel, kappa, bank, &cf, &cr, &ok);
    const double brake = std::min(frac * brake_force_front_N_, cf) + std::min(frac * brake_force_rear_N_, cr);
    decel = (brake + resist) / p.mass_kg;
  }
  return decel;
}

SpeedProfileResult ComputeSpeedProfile(const SpeedLimits& limits, const std::vector<double>& s_m,
                                       const std::vector<double>& kappa, const std::vector<double>& bank,
                                       bool closed, double closing_ds_m) {
  SpeedProfileResult r;
  const int n = static_cast<int>(s_m.size());
  if (n < 2 || kappa.size() != s_m.size() || bank.size() != s_m.size()) {
    r.message = "s, kappa and bank must have the same length of at least 2";
    return r;
  }
  const SpeedProfileOptions& o = limits.options();
  auto ds_of = [&](int i) {
    return i + 1 < n ? s_m[static_cast<std::size_t>(i + 1)] - s_m[static_cast<std::size_t>(i)] : closing_ds_m;
  };
  for (int i = 0; i + 1 < n; ++i) {
    if (!(ds_of(i) > 0.0)) {
      r.message = "arc length must increase at point " + std::to_string(i);
      return r;
    }
  }
  if (closed && !(closing_ds_m > 0.0)) {
    r.message = "closing_ds_m must be positive on a closed line";
    return r;
  }
  r.v_corner_mps.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const std::size_t si = static_cast<std::size_t>(i);
    r.v_corner_mps[si] = std::min(limits.MaxCorneringSpeed(kappa[si], bank[si]), o.v_max_mps);
  }
  std::vector<double> v = r.v_corner_mps;
  const int segments = closed ? n : n - 1;
  const int start = closed ? static_cast<int>(std::min_element(v.begin(), v.end()) - v.begin()) : 0;
  const int laps = closed ? 2 : 1;
  // One step: reach speed from v0 over ds with the acceleration evaluated at the mean speed.
  auto reach = [&](double v0, double ds, double k, double b, bool accelerate) {
    double v1 = v0;
    for (int it = 0; it < 4; ++it) {
      const double vm = 0.5 * (v0 + v1);
      const double a = accelerate ? limits.MaxAcceleration(vm, k, b) : limits.MaxDeceleration(vm, k, b);
      v1 = std::sqrt(std::max(0.0, v0 * v0 + 2.0 * a * ds));
    }
    return v1;
  };
  // Forward: acceleration limit.
  for (int step = 0; step < laps * segments; ++step) {
    const int i = closed ? WrapIndex(start + step, n) : step;
    const int j = closed ? WrapIndex(i + 1, n) : i + 1;
    const std::size_t si = static_cast<std::size_t>(i), sj = static_cast<std::size_t>(j);
    const double k = 0.5 * (kappa[si] + kappa[sj]);
    const double b = 0.5 * (bank[si] + bank[sj]);
    v[sj] = std::min(r.v_corner_mps[sj], reach(v[si], ds_of(i), k, b, true));
  }
  // Backward: braking limit.
  for (int step = 0; step < laps * segments; ++step) {
    const int j = closed ? WrapIndex(start - step, n) : n - 1 - step;
    const int i = closed ? WrapIndex(j - 1, n) : j - 1;
    const std::size_t si = static_cast<std::size_t>(i), sj = static_cast<std::size_t>(j);
    const double k = 0.5 * (kappa[si] + kappa[sj]);
    const double b = 0.5 * (bank[si] + bank[sj]);
    v[si] = std::min(v[si], reach(v[sj], ds_of(i), k, b, false));
  }
  for (double& x : v) x = std::max(x, o.v_min_mps);
  r.v_mps = v;
  r.ax_mps2.assign(static_cast<std::size_t>(n), 0.0);
  r.lap_time_s = 0.0;
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % n;
    const double ds = ds_of(i);
    const double vi = v[static_cast<std::size_t>(i)], vj = v[static_cast<std::size_t>(j)];
    r.ax_mps2[static_cast<std::size_t>(i)] = (vj * vj - vi * vi) / (2.0 * ds);
    r.lap_time_s += 2.0 * ds / (vi + vj);
  }
  if (!closed) r.ax_mps2.back() = r.ax_mps2[static_cast<std::size_t>(n - 2)];
  r.v_top_mps = *std::max_element(v.begin(), v.end());
  r.v_min_mps = *std::min_element(v.begin(), v.end());
  r.status = SpeedProfileResult::Status::kOk;
  r.message = "ok";
  return r;
}

}  // namespace chicane::planning
