#pragma once
// The NLP of the MPC, independent of the solver: variables, bounds, cost, constraints and their
// exact first and second derivatives (sparse). NmpcTnlp hands it to Ipopt; the tests check the
// derivatives against finite differences of these same functions.
//
// Variables (NLP units: physical value / scale, see StateScale/InputScale), stage-major so the
// KKT matrix is banded:
//   stage k = 0..N-1: z_k (10 path states), u_k (3 inputs), track slack, friction slack
//   node N:           z_N (10), track slack
// Constraints, in this order:
//   z_0 = z_init                                             (10)
//   stage k: input rate   |u_k - u_{k-1}| <= rate * dt        (3; u_{-1} = last command sent)
//            track bounds n_k - sigma <= w_left(s_k) - h,  n_k + sigma >= -(w_right(s_k) - h)  (2)
//            friction     utilisation_{front,rear}(z_k) - sigma_f <= eta_max               (2)
//            dynamics     z_{k+1} = RK4^M(z_k, u_k)          (10)
//   node N:  track bounds                                     (2)
// Cost: sum over nodes 1..N of (n/tol_n)^2 + (mu/tol_mu)^2 + ((vx - v_ref(s))/tol_v)^2 (last node
// times terminal_weight), input steps ((u_k - u_{k-1})/tol)^2, a linear brake cost, and L1 + L2
// penalties on every slack.
// Derivatives: Jacobian by forward AutoDiff<13> through the RK4 interval (the shared model inside).
// Hessian of the Lagrangian, exact: for the dynamics, the second-order adjoint of the explicit RK4
// composition. Each interval is a chain of model evaluations v_e = f(z_e, u) whose arguments z_e
// are linear in the interval's start state and earlier v's, so
//   Hessian(lambda' F) = sum_e S_e' Hessian_z(mu_e' f)(z_e, u) S_e,
// with S_e = d(z_e, u)/d(z_k, u_k) from a forward sensitivity pass and mu_e the adjoint of v_e from
// a reverse pass. The per-evaluation Hessians come from nested AutoDiff over only the arguments
// that enter nonlinearly: 9 for the body part (s via the bank, vx, vy, r, steering, throttle and
// brake states, steering command) and 6 for the path kinematics, instead of nested AutoDiff<13>
// through the whole interval (about 2x the work per evaluation). Analytic for the quadratic cost.

#include <array>
#include <memory>
#include <vector>

#include "control/mpc/nmpc_options.h"
#include "control/mpc/path_model.h"
#include "control/mpc/path_reference.h"
#include "models/vehicle_params.h"

namespace chicane::control::mpc {

class NmpcProblem {
 public:
  static constexpr int kStride = kNumPathStates + kNumInputs + 2;  ///< variables per stage
  static constexpr int kRowsPerStage = kNumInputs + 2 + 2 + kNumPathStates;
  static constexpr int kBlock = kNumPathStates + kNumInputs;  ///< dense Hessian block per stage
  static constexpr double kInf = 1e19;  ///< Ipopt's default infinity

  /// Physical value of one NLP unit for each path state and input.
  static constexpr std::array<double, kNumPathStates> kStateScale = {10.0, 1.0, 0.1, 10.0, 1.0,
                                                                     0.1,  0.1, 10.0, 1000.0, 1000.0};
  static constexpr std::array<double, kNumInputs> kInputScale = {0.1, 10.0, 1000.0};

  /// params and options must outlive the problem; options must be valid.
  NmpcProblem(const models::VehicleParams& params, const NmpcOptions& options);
  ~NmpcProblem();
  NmpcProblem(const NmpcProblem&) = delete;
  NmpcProblem& operator=(const NmpcProblem&) = delete;

  /// The data of one solve: reference, initial path state (physical), last command sent
  /// (physical; clamped into the input bounds), gear held over the horizon.
  void SetData(const PathReference* ref, const PathState<double>& z_init, const InputVector<double>& u_prev,
               int gear) noexcept;

  /// Additive model error used by the prediction (constant over the horizon; zero by default).
  /// Kept until changed; applies to every later evaluation.
  void SetDisturbance(const PredictionDisturbance& d) noexcept { ctx_.disturbance = d; }
  const PredictionDisturbance& disturbance() const { return ctx_.disturbance; }

  int horizon() const { return n_; }
  int num_variables() const { return kStride * n_ + kNumPathStates + 1; }
  int num_constraints() const { return kNumPathStates + kRowsPerStage * n_ + 2; }
  int jacobian_nonzeros() const { return static_cast<int>(jac_rows_.size()); }
  int hessian_nonzeros() const { return static_cast<int>(hess_rows_.size()); }

  int Z(int k, int i) const { return kStride * k + i; }
  int U(int k, int j) const { return kStride * k + kNumPathStates + j; }
  int SlackTrack(int k) const { return k < n_ ? kStride * k + kBlock : kStride * n_ + kNumPathStates; }
  int SlackFriction(int k) const { return kStride * k + kBlock + 1; }
  int RowStage(int k) const { return kNumPathStates + kRowsPerStage * k; }
  int RowFinalTrack() const { return kNumPathStates + kRowsPerStage * n_; }

  /// Scale of variable index v (physical = scale * NLP value).
  double VariableScale(int v) const;

  void Bounds(double* x_l, double* x_u, double* g_l, double* g_u) const noexcept;
  double Objective(const double* x) const noexcept;
  void ObjectiveGradient(const double* x, double* grad) const noexcept;
  void Constraints(const double* x, double* g) const noexcept;
  void JacobianStructure(int* rows, int* cols) const noexcept;
  void JacobianValues(const double* x, double* values) const noexcept;
  void HessianStructure(int* rows, int* cols) const noexcept;
  /// Lower triangle of obj_factor * Hessian(f) + sum_i lambda_i * Hessian(g_i).
  void HessianValues(const double* x, double obj_factor, const double* lambda, double* values) const noexcept;

  /// Largest absolute residual of the equality constraints (initial state, dynamics), NLP units.
  double MaxEqualityViolation(const double* x) const noexcept;

  /// Physical path state of node k / input of stage k from an NLP vector.
  PathState<double> StateAt(const double* x, int k) const noexcept;
  InputVector<double> InputAt(const double* x, int k) const noexcept;
  /// Writes a physical state / input into an NLP vector.
  void SetState(int k, const PathState<double>& z, double* x) const noexcept;
  void SetInput(int k, const InputVector<double>& u, double* x) const noexcept;

  const ModelContext& context() const { return ctx_; }
  /// CPU time the derivative worker threads (options().derivative_threads - 1 of them) have spent
  /// on evaluations since construction [s]; the calling thread's own time is not included.
  double worker_cpu_time_s() const noexcept;
  const NmpcOptions& options() const { return opt_; }

 private:
  int HessBlockIndex(int k, int a, int b) const;  ///< slot of (a >= b) in stage/node block k
  struct Scratch;
  struct Workers;
  /// Adds the Hessian of sum_i weight_i F_i(z_k, u_k) (F the interval map, physical) with respect
  /// to the NLP variables (z_k, u_k) to the lower triangle of stage block k.
  void AddIntervalHessian(const double* x, int k, const std::array<double, kNumPathStates>& weight,
                          double* values, Scratch* scratch) const noexcept;
  /// Stage k's constraint part of the Hessian (friction, dynamics) into its block.
  void HessianStage(const double* x, int k, const double* lambda, double* values, Scratch* scratch) const noexcept;
  /// Stage k's Jacobian rows (values from the stage's first slot on).
  void JacobianStage(const double* x, int k, double* values) const noexcept;
  void TrackJacobian(const double* x, int k, double* values) const noexcept;
  /// Stages split over the derivative threads; returns when all are done.
  void ParallelStages(bool hessian, const double* x, const double* lambda, double* values) const noexcept;
  void RunStages(bool hessian, int t, const double* x, const double* lambda, double* values) const noexcept;
  void WorkerLoop(int t) noexcept;

  const NmpcOptions& opt_;
  int n_;
  ModelContext ctx_;
  PathState<double> z_init_{};
  InputVector<double> u_prev_{};
  // Cost weights (1 / tolerance^2) and input rate limits per interval, physical units.
  double q_n_, q_mu_, q_v_;
  std::array<double, kNumInputs> q_du_{};
  std::array<double, kNumInputs> du_max_{};
  std::array<double, kNumInputs> u_lo_{}, u_hi_{};
  // Sparsity, built once.
  std::vector<int> jac_rows_, jac_cols_;
  std::vector<int> hess_rows_, hess_cols_;
  int hess_block_begin_final_ = 0;
  std::vector<int> hess_block_begin_;   ///< first slot of stage k's dense block
  std::vector<int> hess_slack_begin_;   ///< first slot of stage k's slack diagonal(s)
  std::vector<int> hess_cross_begin_;   ///< first slot of the (u_k, u_{k-1}) entries, k >= 1
  std::vector<int> jac_stage_begin_;    ///< first Jacobian slot of stage k
  int jac_stage_begin_final_ = 0;       ///< first Jacobian slot of node N's track rows
  std::vector<std::unique_ptr<Scratch>> scratch_;  ///< per thread: records of the Hessian passes
  std::unique_ptr<Workers> workers_;    ///< null with one derivative thread
};

}  // namespace chicane::control::mpc
