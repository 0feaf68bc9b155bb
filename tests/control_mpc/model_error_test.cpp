// The offset-free part of the MPC: the model-error (disturbance) estimator against a known
// constant model error injected into the plant, its reset and limit behaviour, and the closed-loop
// steady-state offset on a circle when the plant's tyres are 10 % weaker than the MPC believes,
// with the estimator on and off.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "control/mpc/model_error_estimator.h"
#include "control/mpc/mpc_config.h"
#include "control/mpc/nmpc_controller.h"
#include "models/vehicle_params.h"
#include "mpc_test_util.h"

namespace chicane::control::mpc {
namespace {

using testing::SyntheticPath;

constexpr int kGear = 6;
constexpr double kDt = 0.02;

/// The estimator's prediction in the test: the MPC's path model over one cycle with the input
/// held (no delay), 2 RK4 steps, on a fixed reference.
class HeldInputPredictor final : public OneCyclePredictor {
 public:
  HeldInputPredictor(const models::VehicleParams& p, const PathReference& ref, const InputVector<double>& u)
      : u_(u) {
    ctx_.params = &p;
    ctx_.ref = &ref;
    ctx_.gear = kGear;
  }
  bool Predict(const PathState<double>& z_from, const PredictionDisturbance& d,
               PathState<double>* z_to) const noexcept override {
    ModelContext c = ctx_;
    c.disturbance = d;
    IntegrateInterval(c, z_from, u_, kDt, 2, z_to);
    for (double v : *z_to)
      if (!std::isfinite(v)) return false;
    return true;
  }
  double LateralSpecificForce(const PathState<double>& z) const noexcept override {
    PathState<double> zdot{};
    models::ModelOutputs<double> o{};
    ComputeBodyDerivative(ctx_, z, InputVector<double>{z[models::kSteer], 0.0, 0.0}, &zdot, &o);
    return o.specific_force_y_mps2;
  }

 private:
  ModelContext ctx_;
  InputVector<double> u_;
};

class ModelErrorEstimatorTest : public ::testing::Test {
 protected:
  models::VehicleParams p = models::LoadVehicleParams(models::DefaultVehicleFile());
};

// A plant that is the model plus a known constant acceleration error (fine RK4, 1 ms), measured
// like the car: n, mu, vx, r and the accelerometer with noise (fixed seed), vy reported as 0.
// The filter must find the injected error and the plant's vy.
TEST_F(ModelErrorEstimatorTest, ConvergesToAConstantInjectedModelError) {
  SyntheticPath path;
  path.radius_m = 400.0;
  const PathReference ref = path.Reference(0.0, 250, 4.0);
  PredictionDisturbance truth;
  truth.vx_dot_mps2 = 0.4;
  truth.vy_dot_mps2 = -0.8;
  truth.yaw_accel_radps2 = 0.3;
  ModelContext plant;
  plant.params = &p;
  plant.ref = &ref;
  plant.gear = kGear;
  plant.disturbance = truth;
  const double v = 50.0;
  const InputVector<double> u{p.wheelbase_m() / 400.0, 22.0, 0.0};
  PathState<double> z{};
  z[kS] = 10.0;
  z[models::kVx] = v;
  z[models::kYawRate] = v / 400.0;
  z[models::kSteer] = u[kSteerCmd];
  z[models::kThrottle] = u[kThrottleCmd];
  const HeldInputPredictor predictor(p, ref, u);

  ModelErrorEstimatorOptions o;
  ModelErrorEstimator est(o);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  auto measure = [&](const PathState<double>& zt, double* ay) {
    PathState<double> m = zt;
    m[kN] += 0.02 * g(rng);
    m[kMu] += 0.002 * g(rng);
    m[models::kVx] += 0.03 * g(rng);
    m[models::kYawRate] += 0.002 * g(rng);
    m[models::kVy] = 0.0;  // not measured
    *ay = predictor.LateralSpecificForce(zt) + truth.vy_dot_mps2 + 0.05 * g(rng);
    return m;
  };
  double ay = 0.0;
  est.Initialize(measure(z, &ay), 0.0);
  EXPECT_EQ(est.status().code, ModelErrorCode::kInitialised);
  double t = 0.0;
  double sum_dvx = 0.0, sum_dvy = 0.0, sum_dr = 0.0, max_vy_err = 0.0;
  int n_avg = 0;
  for (int c = 0; c < 300; ++c) {  // 6 s
    PathState<double> z1;
    IntegrateInterval(plant, z, u, kDt, 20, &z1);
    z = z1;
    t += kDt;
    const PathState<double> m = measure(z, &ay);
    const ModelErrorStatus& st = est.Update(m, ay, t, predictor);
    ASSERT_TRUE(st.code == ModelErrorCode::kTracking || st.code == ModelErrorCode::kGated) << st.reason;
    if (t > 5.0) {
      const PredictionDisturbance d = est.disturbance();
      sum_dvx += d.vx_dot_mps2;
      sum_dvy += d.vy_dot_mps2;
      sum_dr += d.yaw_accel_radps2;
      ++n_avg;
      max_vy_err = std::max(max_vy_err, std::abs(est.StartState(m)[models::kVy] - z[models::kVy]));
    }
  }
  EXPECT_EQ(est.status().resets, 0);
  // The plant's own vy is far from the reported 0 (the filter's job is to find it).
  EXPECT_GT(std::abs(z[models::kVy]), 0.2);
  EXPECT_NEAR(sum_dvx / n_avg, truth.vx_dot_mps2, 0.08);
  EXPECT_NEAR(sum_dvy / n_avg, truth.vy_dot_mps2, 0.15);
  EXPECT_NEAR(sum_dr / n_avg, truth.yaw_accel_radps2, 0.05);
  EXPECT_LT(max_vy_err, 0.1);
}

TEST_F(ModelErrorEstimatorTest, ClampsResetsAndReportsInvalidInput) {
  SyntheticPath path;
  const PathReference ref = path.Reference(0.0, 250, 4.0);
  const InputVector<double> u{0.0, 20.0, 0.0};
  const HeldInputPredictor predictor(p, ref, u);
  ModelErrorEstimatorOptions o;
  o.max_yaw_accel_radps2 = 0.5;
  ModelErrorEstimator est(o);
  EXPECT_FALSE(est.active());
  EXPECT_EQ(est.disturbance().yaw_accel_radps2, 0.0);

  // A plant with a yaw disturbance of 3 rad/s^2: the estimate stays within its bound.
  ModelContext plant;
  plant.params = &p;
  plant.ref = &ref;
  plant.gear = kGear;
  plant.disturbance.yaw_accel_radps2 = 3.0;
  PathState<double> z{};
  z[kS] = 10.0;
  z[models::kVx] = 40.0;
  z[models::kThrottle] = 20.0;
  est.Initialize(z, 0.0);
  double t = 0.0;
  for (int c = 0; c < 25; ++c) {
    PathState<double> z1;
    IntegrateInterval(plant, z, u, kDt, 10, &z1);
    z = z1;
    t += kDt;
    est.Update(z, std::nan(""), t, predictor);
    EXPECT_LE(std::abs(est.disturbance().yaw_accel_radps2), 0.5 + 1e-12);
  }
  EXPECT_NEAR(est.disturbance().yaw_accel_radps2, 0.5, 1e-12);
  const int resets = est.status().resets;

  // A NaN in the measurement: re-initialised, zero disturbance, said so.
  PathState<double> bad = z;
  bad[models::kYawRate] = std::nan("");
  t += kDt;
  const ModelErrorStatus st = est.Update(bad, 0.0, t, predictor);
  EXPECT_EQ(st.code, ModelErrorCode::kOff);
  EXPECT_EQ(st.resets, resets + 1);
  EXPECT_GT(std::string(st.reason).size(), 0u);
  EXPECT_EQ(est.disturbance().yaw_accel_radps2, 0.0);
  // The next good measurement initialises it again.
  t += kDt;
  EXPECT_EQ(est.Update(z, 0.0, t, predictor).code, ModelErrorCode::kInitialised);
  // A gap longer than max_step_s re-initialises.
  t += 1.0;
  EXPECT_EQ(est.Update(z, 0.0, t, predictor).code, ModelErrorCode::kInitialised);
  EXPECT_EQ(est.status().resets, resets + 3);
  EXPECT_EQ(est.disturbance().vx_dot_mps2, 0.0);
}

TEST_F(ModelErrorEstimatorTest, InvalidOptionsAreRejectedByName) {
  ModelErrorEstimatorOptions o;
  o.gate_sigma = -1.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("gate_sigma"), std::string::npos) << why;
  EXPECT_THROW(ModelErrorEstimator{o}, std::runtime_error);
  o = ModelErrorEstimatorOptions{};
  o.lateral_sigma_m = std::nan("");
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("lateral_sigma_m"), std::string::npos) << why;
}

TEST_F(ModelErrorEstimatorTest, ControllerFileSectionIsValidatedWithFileLineAndKey) {
  auto error_of = [](const std::string& yaml) {
    try {
      MpcControllerOptionsFromString(yaml, "est.yaml");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string unknown = error_of("type: mpc\nmodel_error:\n  enabled: true\n  gain: 3\n");
  EXPECT_NE(unknown.find("est.yaml:4"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("gain"), std::string::npos) << unknown;
  const std::string range = error_of("type: mpc\nmodel_error:\n  gate_sigma: -2\n");
  EXPECT_NE(range.find("est.yaml:3"), std::string::npos) << range;
  EXPECT_NE(range.find("model_error.gate_sigma"), std::string::npos) << range;
  const std::string type = error_of("type: mpc\nmodel_error:\n  enabled: maybe\n");
  EXPECT_NE(type.find("model_error.enabled"), std::string::npos) << type;

  // The shipped file switches it on with the documented defaults; a round trip keeps every field.
  const MpcControllerOptions shipped = LoadMpcControllerOptions(models::SourceDir() + "/config/controllers/mpc.yaml");
  const ModelErrorEstimatorOptions d;
  EXPECT_TRUE(shipped.model_error.enabled);
  EXPECT_EQ(shipped.model_error.use_filtered_state, d.use_filtered_state);
  EXPECT_EQ(shipped.model_error.vy_accel_walk_sigma_mps2, d.vy_accel_walk_sigma_mps2);
  EXPECT_EQ(shipped.model_error.lateral_accel_sigma_mps2, d.lateral_accel_sigma_mps2);
  MpcControllerOptions o;
  o.model_error.enabled = false;
  o.model_error.use_filtered_state = true;
  o.model_error.yaw_accel_walk_sigma_radps2 = 0.123;
  o.model_error.max_rejected_cycles = 17;
  const MpcControllerOptions back = MpcControllerOptionsFromString(MpcControllerOptionsToYaml(o), "roundtrip");
  EXPECT_FALSE(back.model_error.enabled);
  EXPECT_TRUE(back.model_error.use_filtered_state);
  EXPECT_EQ(back.model_error.yaw_accel_walk_sigma_radps2, 0.123);
  EXPECT_EQ(back.model_error.max_rejected_cycles, 17);
}

// The MPC on a 250 m circle at 50 m/s against a world-frame plant whose tyres are 10 % weaker
// (peak friction, cornering stiffness and longitudinal friction x 0.9), 0.04 s delay, measured
// like the car (vy reported as 0, accelerometer). The steady offset over the last second must drop
// with the estimator on.
class MismatchLoop {
 public:
  MismatchLoop(const models::VehicleParams& model, const models::VehicleParams& plant, const SyntheticPath& path,
               const NmpcOptions& opt, const ModelErrorEstimatorOptions& est)
      : plant_(plant), path_(path), opt_(opt), mpc_(model, opt, est) {
    x_ = models::StateVector<double>::Zero();
    x_[models::kVx] = path_.v_ref_mps;
    x_[models::kYawRate] = path_.v_ref_mps * path_.kappa();
    x_[models::kSteer] = model.wheelbase_m() * path_.kappa();
    x_[models::kThrottle] = 25.0;
    last_.steer_rad = x_[models::kSteer];
    last_.throttle_pct = 25.0;
    last_.gear = kGear;
    sent_.push_back({-1.0, last_});
  }
  NmpcMeasurement Measure(PathReference* ref) const {
    double s = 0.0, n = 0.0, mu = 0.0;
    path_.ToPath(x_[models::kX], x_[models::kY], x_[models::kPsi], &s, &n, &mu);
    *ref = path_.Reference(s - 2.0);
    NmpcMeasurement m;
    m.t_s = t_;
    m.s_m = 2.0;
    m.n_m = n;
    m.mu_rad = mu;
    m.vx_mps = x_[models::kVx];
    m.vy_mps = 0.0;  // the car's estimator does not measure vy
    m.yaw_rate_radps = x_[models::kYawRate];
    m.steer_rad = x_[models::kSteer];
    m.throttle_pct = x_[models::kThrottle];
    m.brake_front_kPa = x_[models::kBrakeFront];
    m.brake_rear_kPa = x_[models::kBrakeRear];
    models::StateVector<double> xdot;
    models::ModelOutputs<double> o{};
    models::ComputeStateDerivative(plant_, x_, Active(t_), models::Road<double>{}, &xdot, &o);
    m.lateral_specific_force_mps2 = o.specific_force_y_mps2;
    return m;
  }
  models::Input<double> Active(double tau) const {
    Command a = sent_.front().second;
    for (const auto& e : sent_)
      if (e.first + opt_.actuator_delay_s <= tau + 1e-9) a = e.second;
    models::Input<double> u;
    u.steer_cmd_rad = a.steer_rad;
    u.throttle_cmd_pct = a.throttle_pct;
    u.brake_front_cmd_kPa = a.brake_front_kPa;
    u.brake_rear_cmd_kPa = a.brake_rear_kPa;
    u.gear = a.gear;
    return u;
  }
  /// Runs duration_s; returns the mean offset over the last second. Counts failed cycles.
  double Run(double duration_s, int* failed) {
    PathReference ref;
    if (mpc_.Prepare(Measure(&ref), ref, kGear, last_).code != StatusCode::kOk) return NAN;
    const int cycles = static_cast<int>(std::lround(duration_s / opt_.control_period_s));
    double sum = 0.0;
    int n_last = 0;
    for (int c = 0; c < cycles; ++c) {
      const NmpcMeasurement m = Measure(&ref);
      Command cmd = last_;
      if (mpc_.Step(m, ref, kGear, &cmd).code == StatusCode::kFailed) {
        ++*failed;
        cmd = last_;
        mpc_.RecordSentCommand(cmd, t_);
      }
      last_ = cmd;
      sent_.push_back({t_, cmd});
      for (int i = 0; i < 20; ++i) testing::IntegrateWorld(plant_, Active(t_ + i * 1e-3), 1e-3, 1e-3, &x_);
      t_ += opt_.control_period_s;
      if (t_ > duration_s - 1.0) {
        double s = 0.0, n = 0.0, mu = 0.0;
        path_.ToPath(x_[models::kX], x_[models::kY], x_[models::kPsi], &s, &n, &mu);
        sum += n;
        ++n_last;
      }
    }
    return sum / n_last;
  }
  const NmpcController& mpc() const { return mpc_; }

 private:
  const models::VehicleParams& plant_;
  SyntheticPath path_;
  NmpcOptions opt_;
  NmpcController mpc_;
  models::StateVector<double> x_;
  Command last_;
  std::vector<std::pair<double, Command>> sent_;
  double t_ = 0.0;
};

TEST_F(ModelErrorEstimatorTest, SteadyOffsetOnACircleWithWeakerTyresDropsWithTheEstimator) {
  models::VehicleParams plant = p;
  for (models::AxleTyreParams* t : {&plant.tyre_front, &plant.tyre_rear}) {
    t->pacejka_D *= 0.9;
    t->cornering_stiffness_per_load_per_rad *= 0.9;
    t->longitudinal_friction_coeff *= 0.9;
  }
  SyntheticPath path;
  path.radius_m = 250.0;
  path.v_ref_mps = 50.0;  // 10 m/s^2 lateral
  NmpcOptions o;
  o.max_solve_time_s = 0.0;
  o.horizon_steps = 15;
  ModelErrorEstimatorOptions off;
  off.enabled = false;
  const ModelErrorEstimatorOptions on;
  int failed_off = 0, failed_on = 0;
  MismatchLoop loop_off(p, plant, path, o, off);
  const double n_off = loop_off.Run(4.0, &failed_off);
  MismatchLoop loop_on(p, plant, path, o, on);
  const double n_on = loop_on.Run(4.0, &failed_on);
  EXPECT_EQ(failed_off, 0);
  EXPECT_EQ(failed_on, 0);
  EXPECT_EQ(loop_on.mpc().last().model_error.code, ModelErrorCode::kTracking);
  EXPECT_EQ(loop_off.mpc().last().model_error.code, ModelErrorCode::kOff);
  // Weaker tyres push the car outwards (right of a left turn: n < 0) without the estimator.
  EXPECT_LT(n_off, -0.03) << "n_off " << n_off;
  EXPECT_LT(std::abs(n_on), 0.3 * std::abs(n_off)) << "n_on " << n_on << " n_off " << n_off;
}

}  // namespace
}  // namespace chicane::control::mpc
