#include "identification/identify.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "models/single_track.h"
#include "models/tyre.h"
#include "sim/integrator.h"

namespace chicane::identification {

namespace {

using Segments = std::vector<std::vector<double>>;

/// Passes a steering command through the vehicle's steering actuator (lag and rate limit of the
/// shared model), integrated over each sample interval by sim's RK4 with the command held.
Segments ApplySteeringActuator(const models::VehicleParams& p, const ConditionedLog& c) {
  sim::IntegratorOptions io;
  io.type = sim::IntegratorType::kRk4;
  io.rk4_step_s = c.segments.front().dt_s;
  auto integ = sim::MakeIntegrator(p, io);
  Segments out;
  for (const auto& g : c.segments) {
    std::vector<double> d(g.size());
    models::StateVector<double> x = models::StateVector<double>::Zero();
    double delta = g.steer[0];  // the actuator starts settled on the first command
    models::Input<double> u;
    u.gear = 0;
    const models::Road<double> road;
    for (std::size_t i = 0; i < g.size(); ++i) {
      d[i] = delta;
      x.setZero();
      x[models::kVx] = std::max(g.vx[i], 1.0);
      x[models::kVy] = g.vy[i];
      x[models::kYawRate] = g.r[i];
      x[models::kSteer] = delta;
      u.steer_cmd_rad = g.steer[i];
      const sim::StepStatus st = integ->Advance(g.time(i), g.dt_s, u, road, &x);
      if (!st.ok()) throw std::runtime_error(std::string("steering actuator integration failed: ") + st.message);
      delta = x[models::kSteer];
    }
    out.push_back(std::move(d));
  }
  return out;
}

Segments Shift(const Segments& s, double delay_s, double dt) {
  Segments out;
  for (const auto& v : s) out.push_back(DelaySignal(v, delay_s, dt));
  return out;
}

/// Front-axle delay from the reconstructed road-wheel angle (see identify.h).
double EstimateSteeringDelay(const models::VehicleParams& p, const ConditionedLog& c, const Segments& steer,
                             const AxleSamples& a, double per_load_front, double max_slip, double max_delay,
                             double* corr) {
  Segments cause, effect;
  std::vector<std::vector<std::uint8_t>> valid;
  std::size_t k = 0;
  for (std::size_t s = 0; s < c.segments.size(); ++s) {
    const std::size_t n = c.segments[s].size();
    std::vector<double> x(n, 0.0), y(n, 0.0);
    std::vector<std::uint8_t> v(n, 0);
    for (std::size_t i = 0; i < n; ++i, ++k) {
      const double cf = per_load_front * a.load_front_N[k];
      x[i] = steer[s][i];
      y[i] = steer[s][i] - a.alpha_front_rad[k] + a.force_front_N[k] / cf;
      // Only where the linear reconstruction holds (small force) and the sample is usable.
      v[i] = a.usable[k] && std::abs(a.force_front_N[k] / cf) <= 2.0 * max_slip ? 1 : 0;
    }
    cause.push_back(std::move(x));
    effect.push_back(std::move(y));
    valid.push_back(std::move(v));
  }
  (void)p;
  return EstimateDelay(cause, effect, valid, c.segments.front().dt_s, max_delay, corr);
}

double PriorPerLoad(const models::AxleTyreParams& t, double fz) { return models::AxleCorneringStiffness(t, fz) / fz; }

double MeanUsable(const std::vector<double>& v, const std::vector<std::uint8_t>& m) {
  double s = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (m[i]) {
      s += v[i];
      ++n;
    }
  }
  return n > 0 ? s / static_cast<double>(n) : 0.0;
}

struct AxleFitInputs {
  const std::vector<double>* alpha;
  const std::vector<double>* force;
  const std::vector<double>* var;
  const std::vector<double>* load;
};

AxleFitInputs Front(const AxleSamples& a) { return {&a.alpha_front_rad, &a.force_front_N, &a.var_alpha_front, &a.load_front_N}; }
AxleFitInputs Rear(const AxleSamples& a) { return {&a.alpha_rear_rad, &a.force_rear_N, &a.var_alpha_rear, &a.load_rear_N}; }

/// Linear fit on the small-slip region, selected by the force's slip equivalent F / (c Fz): first
/// with the given per-load stiffness c, then once more with the identified one.
LinearFitResult FitAxleLinear(const AxleSamples& a, const AxleFitInputs& in, const std::vector<std::uint8_t>& mask,
                              LinearFitOptions o, double max_slip, double per_load) {
  o.max_slip_rad = max_slip;
  std::vector<double> sel(in.force->size());
  LinearFitResult r;
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < sel.size(); ++i) sel[i] = (*in.force)[i] / (per_load * (*in.load)[i]);
    r = FitLinearStiffness(a.t_s, *in.alpha, *in.force, *in.var, *in.load, mask, sel, o);
    if (!r.ok) break;
    per_load = r.per_load_per_rad;
  }
  return r;
}

/// Peak-factor ratio D(Fz) / D of the prior tyre at each sample's load (1 without load sensitivity).
std::vector<double> NormalisedForce(const models::AxleTyreParams& t, const AxleFitInputs& in) {
  std::vector<double> y(in.force->size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double fz = (*in.load)[i];
    const double lf = t.model == models::TyreModel::kPacejka ? models::PacejkaPeakFactor(t, 0.5 * fz) / t.pacejka_D : 1.0;
    y[i] = (*in.force)[i] / (fz * lf);
  }
  return y;
}

std::array<double, 4> PriorShape(const models::AxleTyreParams& t) {
  if (t.model == models::TyreModel::kPacejka) return {t.pacejka_B, t.pacejka_C, t.pacejka_D, t.pacejka_E};
  // A linear prior: a mild curve with the same slope at the origin.
  const double c = 1.5, d = 1.5;
  return {t.cornering_stiffness_per_load_per_rad / (c * d), c, d, 0.0};
}

/// Writes the identified tyre of one axle into *t; returns a description.
std::string WriteTyre(const AxleResult& r, double load_N, models::AxleTyreParams* t) {
  std::ostringstream m;
  m << r.axle << ": ";
  const bool lin_ok = r.linear.ok;
  if (r.pacejka.ok && r.pacejka.identifiable) {
    t->model = models::TyreModel::kPacejka;
    t->pacejka_B = r.pacejka.params[0];
    t->pacejka_C = r.pacejka.params[1];
    t->pacejka_D = r.pacejka.params[2];
    t->pacejka_E = r.pacejka.params[3];
    t->cornering_stiffness_per_load_per_rad =
        lin_ok ? r.linear.per_load_per_rad : r.pacejka.params[0] * r.pacejka.params[1] * r.pacejka.params[2];
    m << "Pacejka B, C, D, E fitted (identifiable); linear coefficient from the "
      << (lin_ok ? "small-slip fit" : "Pacejka slope");
  } else if (lin_ok) {
    t->cornering_stiffness_per_load_per_rad = r.linear.per_load_per_rad;
    if (t->model == models::TyreModel::kPacejka) {
      const double lf = models::PacejkaPeakFactor(*t, 0.5 * load_N) / t->pacejka_D;
      t->pacejka_B = r.linear.per_load_per_rad / (t->pacejka_C * t->pacejka_D * lf);
      m << "Pacejka not identifiable from this data: C, D, E kept from the prior, B scaled so that B C D matches "
           "the identified small-slip stiffness";
    } else {
      m << "linear model with the identified per-load stiffness";
    }
  } else {
    m << "no usable fit: prior tyre kept";
  }
  return m.str();
}

ValidationResult Validate(const models::VehicleParams& prior, const models::VehicleParams& identified,
                          const ConditionedLog& c, const Segments& steer, const std::function<bool(double)>& held_out,
                          const IdentifyOptions& o) {
  ValidationResult v;
  v.window_s = o.validation_window_s;
  if (o.holdout_fraction <= 0.0) {
    v.message = "no held-out data (holdout_fraction = 0)";
    return v;
  }
  const double dt = c.segments.front().dt_s;
  const auto wn = static_cast<std::size_t>(std::lround(o.validation_window_s / dt));
  struct Window {
    std::size_t seg, start;
  };
  std::vector<Window> all;
  for (std::size_t s = 0; s < c.segments.size(); ++s) {
    const auto& g = c.segments[s];
    for (std::size_t i = 0; i + wn < g.size(); i += wn) {
      bool fast = true;
      for (std::size_t k = i; k <= i + wn; ++k) {
        if (g.vx[k] < o.samples.min_speed_mps || !held_out(g.time(k))) {
          fast = false;
          break;
        }
      }
      if (fast) all.push_back({s, i});
    }
  }
  if (all.empty()) {
    v.message = "no held-out window of " + std::to_string(o.validation_window_s) + " s above the minimum speed";
    return v;
  }
  std::vector<Window> use;
  const std::size_t nmax = static_cast<std::size_t>(o.max_validation_windows);
  if (all.size() <= nmax) {
    use = all;
  } else {
    for (std::size_t k = 0; k < nmax; ++k) use.push_back(all[k * all.size() / nmax]);
  }
  sim::IntegratorOptions io;
  io.type = sim::IntegratorType::kRk4;
  io.rk4_step_s = dt;
  auto run = [&](const models::VehicleParams& p, double* rmse_r, double* rmse_vy) {
    auto integ = sim::MakeIntegrator(p, io);
    double sr = 0.0, sv = 0.0;
    std::size_t n = 0;
    for (const auto& w : use) {
      const auto& g = c.segments[w.seg];
      models::StateVector<double> x = models::StateVector<double>::Zero();
      x[models::kVy] = g.vy[w.start];
      x[models::kYawRate] = g.r[w.start];
      for (std::size_t k = w.start; k < w.start + wn; ++k) {
        // Forward speed and steering are prescribed from the log (held at the interval's midpoint
        // value, second-order accurate); vy and r are predicted.
        const double steer_mid = 0.5 * (steer[w.seg][k] + steer[w.seg][k + 1]);
        x[models::kVx] = 0.5 * (g.vx[k] + g.vx[k + 1]);
        x[models::kSteer] = steer_mid;
        models::Input<double> u;
        u.steer_cmd_rad = steer_mid;
        u.gear = g.gear.empty() ? 0 : static_cast<int>(std::lround(g.gear[k]));
        if (u.gear < 0 || u.gear > p.num_gears()) u.gear = 0;
        const double thr = g.throttle.empty() ? 0.0 : g.throttle[k];
        u.throttle_cmd_pct = thr;
        x[models::kThrottle] = thr;
        x[models::kBrakeFront] = u.brake_front_cmd_kPa = g.brake_front.empty() ? 0.0 : g.brake_front[k];
        x[models::kBrakeRear] = u.brake_rear_cmd_kPa = g.brake_rear.empty() ? 0.0 : g.brake_rear[k];
        models::Road<double> road;
        road.bank_rad = g.bank.empty() ? 0.0 : g.bank[k];
        const sim::StepStatus st = integ->Advance(g.time(k), dt, u, road, &x);
        if (!st.ok()) throw std::runtime_error(std::string("validation integration failed: ") + st.message);
        const double er = x[models::kYawRate] - g.r[k + 1];
        const double ev = x[models::kVy] - g.vy[k + 1];
        sr += er * er;
        sv += ev * ev;
        ++n;
      }
    }
    *rmse_r = std::sqrt(sr / static_cast<double>(n));
    *rmse_vy = std::sqrt(sv / static_cast<double>(n));
    return n;
  };
  v.samples = run(prior, &v.yaw_rate_rmse_prior_radps, &v.vy_rmse_prior_mps);
  run(identified, &v.yaw_rate_rmse_identified_radps, &v.vy_rmse_identified_mps);
  v.windows = static_cast<int>(use.size());
  v.ok = true;
  v.message = "vx and steering prescribed from the log, vy and yaw rate predicted from each window's first sample";
  return v;
}

}  // namespace

bool IdentifyOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  std::string sub;
  if (!conditioning.IsValid(&sub)) return fail(("conditioning." + sub).c_str());
  if (!samples.IsValid(&sub)) return fail(("samples." + sub).c_str());
  if (!linear.IsValid(&sub)) return fail(("linear." + sub).c_str());
  if (!pacejka.IsValid(&sub)) return fail(("pacejka." + sub).c_str());
  if (!(linear_region_deviation > 0.0 && linear_region_deviation < 0.5)) return fail("linear_region_deviation: must be in (0, 0.5)");
  if (!(linear_max_slip_rad >= 0.0 && linear_max_slip_rad <= 0.5)) return fail("linear_max_slip_rad: must be in [0, 0.5]");
  if (!(max_delay_s > 0.0 && max_delay_s <= 1.0)) return fail("max_delay_s: must be in (0, 1]");
  if (!(std::abs(fixed_delay_s) <= 1.0)) return fail("fixed_delay_s: must be in [-1, 1]");
  if (!(holdout_fraction >= 0.0 && holdout_fraction <= 0.5)) return fail("holdout_fraction: must be in [0, 0.5]");
  if (!(holdout_block_s >= 1.0 && holdout_block_s <= 3600.0 && holdout_block_s >= validation_window_s))
    return fail("holdout_block_s: must be in [1, 3600] and at least validation_window_s");
  if (!(validation_window_s >= 0.1 && validation_window_s <= 60.0)) return fail("validation_window_s: must be in [0.1, 60]");
  if (max_validation_windows < 1 || max_validation_windows > 1000000) return fail("max_validation_windows: must be in [1, 1e6]");
  if (!(sensitivity_mass_rel > 0.0 && sensitivity_mass_rel < 0.5)) return fail("sensitivity_mass_rel: must be in (0, 0.5)");
  if (!(sensitivity_inertia_rel > 0.0 && sensitivity_inertia_rel < 0.5)) return fail("sensitivity_inertia_rel: must be in (0, 0.5)");
  if (!(sensitivity_cg_shift_m > 0.0 && sensitivity_cg_shift_m < 0.5)) return fail("sensitivity_cg_shift_m: must be in (0, 0.5)");
  return true;
}

double SmallSlipLimit(const models::AxleTyreParams& tyre, double fz_axle_N, double deviation) {
  const double cap = 0.1;
  if (tyre.model == models::TyreModel::kLinear) return cap;
  const double c = models::AxleCorneringStiffness(tyre, fz_axle_N);
  for (int k = 1; k <= 10000; ++k) {
    const double a = cap * k / 10000.0;
    const double f = models::PureLateralForce(tyre, fz_axle_N, a, 1.0);
    if (f < (1.0 - deviation) * c * a) return a;
  }
  return cap;
}

IdentificationResult Identify(const LogData& log, const models::VehicleParams& prior, const IdentifyOptions& o,
                              const models::VehicleParams* truth) {
  std::string err;
  if (!o.IsValid(&err)) throw std::runtime_error("IdentifyOptions: " + err);
  if (!prior.IsValid(&err)) throw std::runtime_error("prior vehicle: " + err);
  IdentificationResult res;
  res.issues = log.issues;
  res.rows_read = log.rows_read;
  res.samples_read = log.size();
  res.steering_source = log.steering_source;

  const ConditionedLog c = ConditionLog(log, o.conditioning);
  res.issues.insert(res.issues.end(), c.issues.begin(), c.issues.end());
  res.noise = c.noise;
  res.sample_rate_hz = c.sample_rate_hz;
  res.samples_conditioned = c.size();
  res.segments = c.segments.size();
  const double dt = c.segments.front().dt_s;

  Segments steer_base;
  if (log.steering_source == SteeringSource::kCommand) {
    steer_base = ApplySteeringActuator(prior, c);
  } else {
    for (const auto& g : c.segments) steer_base.push_back(g.steer);
  }

  // First pass: zero delay, prior stiffness.
  AxleSamples a = ComputeAxleSamples(prior, c, steer_base, log.ay_kind, o.samples);
  const double fzf_mean = MeanUsable(a.load_front_N, a.usable);
  const double fzr_mean = MeanUsable(a.load_rear_N, a.usable);
  if (fzf_mean <= 0.0) throw std::runtime_error(log.source + ": no sample above the minimum speed of " +
                                                std::to_string(o.samples.min_speed_mps) + " m/s");
  const double slip_f = o.linear_max_slip_rad > 0.0 ? o.linear_max_slip_rad
                                                    : SmallSlipLimit(prior.tyre_front, fzf_mean, o.linear_region_deviation);
  const double slip_r = o.linear_max_slip_rad > 0.0 ? o.linear_max_slip_rad
                                                    : SmallSlipLimit(prior.tyre_rear, fzr_mean, o.linear_region_deviation);
  res.front.axle = "front";
  res.rear.axle = "rear";
  res.front.linear_max_slip_rad = slip_f;
  res.rear.linear_max_slip_rad = slip_r;

  // Training / held-out split: interleaved blocks of holdout_block_s, every k-th block held out
  // (k = round(1 / holdout_fraction)), so every manoeuvre of a log is seen by both parts.
  const double t0_all = a.t_s.front();
  const int every = o.holdout_fraction > 0.0 ? std::max(2, static_cast<int>(std::lround(1.0 / o.holdout_fraction))) : 0;
  auto held_out = [&, every](double t) {
    if (every == 0) return false;
    const auto block = static_cast<long long>(std::floor((t - t0_all) / o.holdout_block_s));
    return block % every == every - 1;
  };
  res.holdout_every_nth_block = every;
  auto training = [&](const AxleSamples& s) {
    std::vector<std::uint8_t> m(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) m[i] = s.usable[i] && !held_out(s.t_s[i]) ? 1 : 0;
    return m;
  };

  Segments steer = steer_base;
  double delay = o.estimate_delay ? 0.0 : o.fixed_delay_s;
  if (o.estimate_delay) {
    double per_load = PriorPerLoad(prior.tyre_front, fzf_mean);
    for (int pass = 0; pass < 2; ++pass) {
      delay = EstimateSteeringDelay(prior, c, steer_base, a, per_load, slip_f, o.max_delay_s, &res.delay_correlation);
      if (pass == 0) res.delay_first_pass_s = delay;
      steer = Shift(steer_base, delay, dt);
      a = ComputeAxleSamples(prior, c, steer, log.ay_kind, o.samples);
      const LinearFitResult lf = FitAxleLinear(a, Front(a), training(a), o.linear, slip_f, per_load);
      if (!lf.ok) break;
      per_load = lf.per_load_per_rad;
      // The reconstruction compares against the unshifted signal: recompute samples with it.
      if (pass == 0) a = ComputeAxleSamples(prior, c, steer_base, log.ay_kind, o.samples);
    }
    res.delay_estimated = true;
    if (res.delay_correlation < 0.5) {
      std::ostringstream m;
      m << "steering delay: cross-correlation peak only " << res.delay_correlation
        << " (little steering excitation or a poor prior): the delay of " << delay << " s is uncertain";
      res.warnings.push_back(m.str());
    }
  } else if (delay != 0.0) {
    steer = Shift(steer_base, delay, dt);
    a = ComputeAxleSamples(prior, c, steer, log.ay_kind, o.samples);
  }
  res.delay_s = delay;
  if (log.steering_source == SteeringSource::kMeasured && std::abs(delay) > 0.02) {
    std::ostringstream m;
    m << "measured steering leads the response by " << delay << " s: a delayed or filtered steering sensor?";
    res.warnings.push_back(m.str());
  }

  const std::vector<std::uint8_t> train = training(a);
  res.training_mask = train;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a.usable[i]) {
      ++res.samples_usable;
      if (train[i]) ++res.samples_training;
      else ++res.samples_holdout;
    }
  }
  res.dropped_low_speed = a.dropped_low_speed;
  res.dropped_braking = a.dropped_braking;

  const double sel_f = PriorPerLoad(prior.tyre_front, fzf_mean), sel_r = PriorPerLoad(prior.tyre_rear, fzr_mean);
  res.front.linear = FitAxleLinear(a, Front(a), train, o.linear, slip_f, sel_f);
  res.rear.linear = FitAxleLinear(a, Rear(a), train, o.linear, slip_r, sel_r);
  PacejkaFitOptions po = o.pacejka;
  res.front.pacejka = FitPacejka(a.alpha_front_rad, NormalisedForce(prior.tyre_front, Front(a)), train,
                                 PriorShape(prior.tyre_front), po);
  res.rear.pacejka = FitPacejka(a.alpha_rear_rad, NormalisedForce(prior.tyre_rear, Rear(a)), train,
                                PriorShape(prior.tyre_rear), po);
  for (AxleResult* ax : {&res.front, &res.rear}) {
    const bool front = ax == &res.front;
    const double load = ax->linear.ok ? ax->linear.load_N : (front ? fzf_mean : fzr_mean);
    ax->prior_stiffness_N_per_rad = models::AxleCorneringStiffness(front ? prior.tyre_front : prior.tyre_rear, load);
    if (truth != nullptr) {
      const auto& tt = front ? truth->tyre_front : truth->tyre_rear;
      ax->truth_stiffness_N_per_rad = models::AxleCorneringStiffness(tt, load);
      ax->truth_per_load_per_rad = *ax->truth_stiffness_N_per_rad / load;
    }
    if (!ax->linear.ok) res.warnings.push_back(ax->axle + " linear stiffness: " + ax->linear.message);
    else if (!ax->linear.message.empty()) res.warnings.push_back(ax->axle + " linear stiffness: " + ax->linear.message);
    for (const auto& w : ax->pacejka.warnings) res.warnings.push_back(ax->axle + " Pacejka: " + w);
    if (!ax->pacejka.ok) res.warnings.push_back(ax->axle + " Pacejka: " + ax->pacejka.message);
  }

  // Sensitivity to mass, inertia and CoG position (the same log and steering).
  {
    LinearFitOptions lo = o.linear;
    lo.bootstrap_samples = 50;
    auto one = [&](const std::string& name, double value, double perturbed, models::VehicleParams p) {
      const AxleSamples s = ComputeAxleSamples(p, c, steer, log.ay_kind, o.samples);
      const auto mk = training(s);
      const LinearFitResult f = FitAxleLinear(s, Front(s), mk, lo, slip_f, sel_f);
      const LinearFitResult r = FitAxleLinear(s, Rear(s), mk, lo, slip_r, sel_r);
      SensitivityEntry e;
      e.parameter = name;
      e.value = value;
      e.perturbed = perturbed;
      e.front_N_per_rad = f.stiffness_N_per_rad;
      e.rear_N_per_rad = r.stiffness_N_per_rad;
      e.front_rel_change = res.front.linear.ok ? f.stiffness_N_per_rad / res.front.linear.stiffness_N_per_rad - 1.0 : 0.0;
      e.rear_rel_change = res.rear.linear.ok ? r.stiffness_N_per_rad / res.rear.linear.stiffness_N_per_rad - 1.0 : 0.0;
      res.sensitivity.push_back(e);
    };
    for (double sgn : {1.0, -1.0}) {
      models::VehicleParams p = prior;
      p.mass_kg *= 1.0 + sgn * o.sensitivity_mass_rel;
      one("mass_kg", prior.mass_kg, p.mass_kg, p);
      p = prior;
      p.yaw_inertia_kg_m2 *= 1.0 + sgn * o.sensitivity_inertia_rel;
      one("yaw_inertia_kg_m2", prior.yaw_inertia_kg_m2, p.yaw_inertia_kg_m2, p);
      p = prior;
      p.cg_to_front_axle_m += sgn * o.sensitivity_cg_shift_m;
      p.cg_to_rear_axle_m -= sgn * o.sensitivity_cg_shift_m;
      one("cg_to_front_axle_m", prior.cg_to_front_axle_m, p.cg_to_front_axle_m, p);
    }
  }

  // Identified vehicle.
  res.identified = prior;
  res.identified.name = prior.name + " (identified from " + log.source + ")";
  res.identified.source_file.clear();
  const std::string wf = WriteTyre(res.front, res.front.linear.ok ? res.front.linear.load_N : fzf_mean, &res.identified.tyre_front);
  const std::string wr = WriteTyre(res.rear, res.rear.linear.ok ? res.rear.linear.load_N : fzr_mean, &res.identified.tyre_rear);
  res.tyre_written = wf + "; " + wr;
  if (!res.identified.IsValid(&err)) {
    res.warnings.push_back("identified tyre out of the vehicle file's ranges (" + err + "): prior kept");
    res.identified.tyre_front = prior.tyre_front;
    res.identified.tyre_rear = prior.tyre_rear;
  }

  res.validation = Validate(prior, res.identified, c, steer, held_out, o);
  res.samples = std::move(a);
  res.ok = res.front.linear.ok && res.rear.linear.ok;
  res.message = res.ok ? "ok" : "linear stiffness not identified for every axle (see warnings)";
  return res;
}

}  // namespace chicane::identification
