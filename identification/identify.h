#pragma once
// The identification pipeline: log -> conditioning -> steering delay -> axle forces and slip
// angles -> linear stiffness and Pacejka fits per axle -> sensitivity -> validation on held-out
// log -> report and identified vehicle parameters.
//
// Steering delay: the road-wheel angle the tyres saw is reconstructed from the response,
// delta_rec = alpha_f,rec + atan((vy + lf r) / vx) with alpha_f,rec = F_yf / C_f (C_f the prior
// stiffness on the first pass, the identified one on the second), and cross-correlated with the
// logged steering signal; the logged signal is then shifted by the delay found. A steering command
// is first passed through the vehicle file's steering actuator (the shared model, integrated by
// sim's integrator), so the delay found is the pure dead time on top of the actuator lag.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "identification/axle_forces.h"
#include "identification/conditioning.h"
#include "identification/fits.h"
#include "identification/log_reader.h"
#include "models/vehicle_params.h"

namespace chicane::identification {

struct IdentifyOptions {
  ConditioningOptions conditioning;
  AxleSampleOptions samples;
  LinearFitOptions linear;   ///< max_slip_rad is set per axle from the prior unless linear_max_slip_rad > 0
  PacejkaFitOptions pacejka;
  /// Small-slip region: |alpha| where the prior tyre curve falls this far below its tangent
  /// (e.g. 0.05 = 5 %), per axle; the cubic term of the linear fit absorbs the curvature there
  /// (its remaining bias on the slope is below 0.1 % at 5 % for the AV-24's tyres). Domain (0, 0.5).
  double linear_region_deviation = 0.05;
  /// If > 0, overrides the automatic small-slip limit for both axles [rad].
  double linear_max_slip_rad = 0.0;
  bool estimate_delay = true;
  /// Search range of the steering delay [s] (both signs). Domain (0, 1].
  double max_delay_s = 0.25;
  /// Fixed steering delay used when estimate_delay is false [s].
  double fixed_delay_s = 0.0;
  /// Share of the log held out for validation: interleaved blocks of holdout_block_s, every
  /// round(1 / holdout_fraction)-th block held out (so each manoeuvre is in both parts). Domain
  /// [0, 0.5]; 0 = no validation.
  double holdout_fraction = 0.3;
  double holdout_block_s = 10.0;  ///< Domain [1, 3600]; at least validation_window_s.
  /// Validation windows: each starts from the measured state and predicts this long [s]. Domain [0.1, 60].
  double validation_window_s = 2.0;
  int max_validation_windows = 300;  ///< evenly spaced over the held-out part. Domain [1, 1e6].
  /// Sensitivity: relative changes of mass and yaw inertia, and a CoG shift along x [m].
  double sensitivity_mass_rel = 0.05;
  double sensitivity_inertia_rel = 0.10;
  double sensitivity_cg_shift_m = 0.05;
  bool IsValid(std::string* error) const;
};

struct AxleResult {
  std::string axle;  ///< "front" / "rear"
  double linear_max_slip_rad = 0.0;
  LinearFitResult linear;
  PacejkaFitResult pacejka;
  /// Truth, when a truth vehicle is given: the model's axle stiffness at linear.load_N.
  std::optional<double> truth_stiffness_N_per_rad;
  std::optional<double> truth_per_load_per_rad;
  double prior_stiffness_N_per_rad = 0.0;  ///< the prior vehicle's at linear.load_N
};

struct SensitivityEntry {
  std::string parameter;  ///< "mass_kg", "yaw_inertia_kg_m2", "cg_to_front_axle_m"
  double value = 0.0, perturbed = 0.0;
  double front_N_per_rad = 0.0, rear_N_per_rad = 0.0;
  double front_rel_change = 0.0, rear_rel_change = 0.0;
};

struct ValidationResult {
  bool ok = false;
  std::string message;
  int windows = 0;
  double window_s = 0.0;
  std::size_t samples = 0;
  double yaw_rate_rmse_prior_radps = 0.0, yaw_rate_rmse_identified_radps = 0.0;
  double vy_rmse_prior_mps = 0.0, vy_rmse_identified_mps = 0.0;
};

struct IdentificationResult {
  bool ok = false;
  std::string message;
  std::vector<LogIssue> issues;  ///< reader and conditioning: what was dropped or assumed
  std::vector<std::string> warnings;
  std::size_t rows_read = 0, samples_read = 0, samples_conditioned = 0, segments = 0;
  std::size_t samples_usable = 0, samples_training = 0, samples_holdout = 0;
  std::size_t dropped_low_speed = 0, dropped_braking = 0;
  NoiseEstimate noise;
  double sample_rate_hz = 0.0;  ///< the rate the log was conditioned at
  double delay_s = 0.0, delay_first_pass_s = 0.0, delay_correlation = 0.0;
  bool delay_estimated = false;
  SteeringSource steering_source = SteeringSource::kMeasured;
  AxleResult front, rear;
  std::vector<SensitivityEntry> sensitivity;
  ValidationResult validation;
  std::string tyre_written;  ///< how identified.yaml's tyres were set
  models::VehicleParams identified;
  AxleSamples samples;       ///< final samples (for plots)
  std::vector<std::uint8_t> training_mask;
  int holdout_every_nth_block = 0;  ///< 0 = nothing held out
};

/// Runs the pipeline on a read log with the prior vehicle. `truth` (optional) is the vehicle the
/// log was made with, for the truth comparison. Throws std::runtime_error for invalid options or
/// unusable input (see the reader and conditioning); fit failures come back in the result.
IdentificationResult Identify(const LogData& log, const models::VehicleParams& prior, const IdentifyOptions& options,
                              const models::VehicleParams* truth = nullptr);

/// The report as JSON (units in every key).
nlohmann::json ReportToJson(const IdentificationResult& r, const IdentifyOptions& options);

/// The slip angle where the tyre's curve has fallen `deviation` below its tangent at the origin
/// (the shared tyre model at load fz_axle_N); 0.1 rad cap. For a linear tyre: the cap.
double SmallSlipLimit(const models::AxleTyreParams& tyre, double fz_axle_N, double deviation);

}  // namespace chicane::identification
