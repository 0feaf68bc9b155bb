#include "identification/axle_forces.h"

#include <cmath>
#include <stdexcept>

#include "models/single_track.h"

namespace chicane::identification {

bool AxleSampleOptions::IsValid(std::string* error) const {
  if (!(min_speed_mps >= 1.0 && min_speed_mps <= 100.0)) {
    if (error) *error = "min_speed_mps: must be in [1, 100]";
    return false;
  }
  if (!(max_brake_kPa >= 0.0 && max_brake_kPa <= 1e4)) {
    if (error) *error = "max_brake_kPa: must be in [0, 1e4]";
    return false;
  }
  return true;
}

AxleSamples ComputeAxleSamples(const models::VehicleParams& p, const ConditionedLog& log,
                               const std::vector<std::vector<double>>& steer_rad, LateralAccelerationKind ay_kind,
                               const AxleSampleOptions& o) {
  std::string err;
  if (!o.IsValid(&err)) throw std::runtime_error("AxleSampleOptions: " + err);
  if (steer_rad.size() != log.segments.size()) throw std::invalid_argument("ComputeAxleSamples: steering per segment");
  const double m = p.mass_kg;
  const double iz = p.yaw_inertia_kg_m2;
  const double lf = p.cg_to_front_axle_m;
  const double lr = p.cg_to_rear_axle_m;
  const double L = p.wheelbase_m();
  const NoiseEstimate& ne = log.noise;
  AxleSamples a;
  const std::size_t n = log.size();
  for (auto* v : {&a.t_s, &a.vx_mps, &a.ax_mps2, &a.ay_mps2, &a.alpha_front_rad, &a.alpha_rear_rad, &a.force_front_N,
                  &a.force_rear_N, &a.load_front_N, &a.load_rear_N, &a.var_alpha_front, &a.var_alpha_rear}) {
    v->reserve(n);
  }
  a.usable.reserve(n);
  a.segment.reserve(n);
  for (std::size_t s = 0; s < log.segments.size(); ++s) {
    const UniformSegment& g = log.segments[s];
    for (std::size_t i = 0; i < g.size(); ++i) {
      const double vx = g.vx[i];
      const double delta = steer_rad[s][i];
      const double bank = g.bank.empty() ? 0.0 : g.bank[i];
      double ay = g.ay[i];
      if (ay_kind == LateralAccelerationKind::kKinematic) ay -= p.gravity_mps2 * std::sin(bank);
      const double fyf_body = (m * lr * ay + iz * g.r_dot[i]) / L;
      const double fyr_body = (m * lf * ay - iz * g.r_dot[i]) / L;
      const double vx_slip = std::max(vx, 1.0);
      double af = 0.0, ar = 0.0;
      models::ComputeSlipAngles(p, vx_slip, g.vy[i], g.r[i], delta, &af, &ar);
      const double fyf = fyf_body / std::cos(delta);
      // Drag and rolling resistance as the shared model has them at this state (in neutral: only
      // its resistance outputs are read).
      models::StateVector<double> x = models::StateVector<double>::Zero();
      x[models::kVx] = vx;
      x[models::kVy] = g.vy[i];
      x[models::kYawRate] = g.r[i];
      x[models::kSteer] = delta;
      models::Input<double> u;
      u.gear = 0;
      models::Road<double> road;
      road.bank_rad = bank;
      models::StateVector<double> xdot;
      models::ModelOutputs<double> mo;
      models::ComputeStateDerivative(p, x, u, road, &xdot, &mo);
      // Rear drive force from the longitudinal balance (no front longitudinal force: braking
      // samples are not used): m a_x = -F_yf sin(delta) + F_xr - drag - roll.
      const double fxr = m * g.ax[i] + fyf * std::sin(delta) + mo.drag_force_N + mo.rolling_resistance_N;
      // Load transfer from the tyres' longitudinal force less drag, as in the model.
      double fzf = 0.0, fzr = 0.0;
      models::ComputeNormalLoads(p, vx, (fxr - mo.drag_force_N) / m, bank, &fzf, &fzr);
      // The drive force takes its share of the rear tyres' friction (the model's friction ellipse):
      // divide it out so the fits see the pure-slip lateral force.
      const double a_probe = 1e-3;
      const double share = models::ComputeAxleForces(p.tyre_rear, fzr, a_probe, fxr, 1.0).fy_N /
                           models::PureLateralForce(p.tyre_rear, fzr, a_probe, 1.0);
      const double fyr = fyr_body / share;
      a.t_s.push_back(g.time(i));
      a.vx_mps.push_back(vx);
      a.ax_mps2.push_back(g.ax[i]);
      a.ay_mps2.push_back(ay);
      a.alpha_front_rad.push_back(af);
      a.alpha_rear_rad.push_back(ar);
      a.force_front_N.push_back(fyf);
      a.force_rear_N.push_back(fyr);
      a.load_front_N.push_back(fzf);
      a.load_rear_N.push_back(fzr);
      const double inv_v2 = 1.0 / (vx_slip * vx_slip);
      const double var_vy = ne.vy_mps * ne.vy_mps, var_r = ne.yaw_rate_radps * ne.yaw_rate_radps;
      a.var_alpha_front.push_back(ne.steer_rad * ne.steer_rad + (var_vy + lf * lf * var_r) * inv_v2);
      a.var_alpha_rear.push_back((var_vy + lr * lr * var_r) * inv_v2);
      const bool fast = vx >= o.min_speed_mps;
      const bool braking = (!g.brake_front.empty() && g.brake_front[i] > o.max_brake_kPa) ||
                           (!g.brake_rear.empty() && g.brake_rear[i] > o.max_brake_kPa);
      if (!fast) ++a.dropped_low_speed;
      if (fast && braking) ++a.dropped_braking;
      a.usable.push_back(fast && !braking ? 1 : 0);
      a.segment.push_back(static_cast<std::uint32_t>(s));
    }
  }
  return a;
}

}  // namespace chicane::identification
