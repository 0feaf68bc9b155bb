#include "planning/min_curvature.h"

#include "common/ipopt_lock.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <stdexcept>

namespace chicane::planning {
namespace {

using Ipopt::Index;
using Ipopt::Number;

/// The QP  min 1/2 d^T H d + g^T d  s.t.  lo <= d <= hi  with H banded, stored as its lower triangle.
class BandedQp : public Ipopt::TNLP {
 public:
  int n = 0;
  std::vector<Index> rows, cols;  ///< lower triangle (row >= col)
  std::vector<double> h;          ///< values
  std::vector<double> g, lo, hi;
  std::vector<double> solution;
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;

  bool get_nlp_info(Index& nv, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    nv = n;
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = static_cast<Index>(h.size());
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number*, Number*) override {
    std::copy(lo.begin(), lo.end(), x_l);
    std::copy(hi.begin(), hi.end(), x_u);
    return true;
  }
  bool get_starting_point(Index, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (init_x) {
      for (int i = 0; i < n; ++i) x[i] = std::clamp(0.0, lo[static_cast<std::size_t>(i)], hi[static_cast<std::size_t>(i)]);
    }
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = 0.0;
    for (std::size_t k = 0; k < h.size(); ++k) {
      const double v = h[k] * x[rows[k]] * x[cols[k]];
      f += rows[k] == cols[k] ? 0.5 * v : v;
    }
    for (int i = 0; i < n; ++i) f += g[static_cast<std::size_t>(i)] * x[i];
    return true;
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    for (int i = 0; i < n; ++i) grad[i] = g[static_cast<std::size_t>(i)];
    for (std::size_t k = 0; k < h.size(); ++k) {
      grad[rows[k]] += h[k] * x[cols[k]];
      if (rows[k] != cols[k]) grad[cols[k]] += h[k] * x[rows[k]];
    }
    return true;
  }
  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override { return true; }
  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index, Index* iRow,
              Index* jCol, Number* values) override {
    if (values == nullptr) {
      std::copy(rows.begin(), rows.end(), iRow);
      std::copy(cols.begin(), cols.end(), jCol);
    } else {
      for (std::size_t k = 0; k < h.size(); ++k) values[k] = obj_factor * h[k];
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn s, Index nv, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status = s;
    solution.assign(x, x + nv);
  }
};

double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

double SumSquaredCurvature(const Polyline& p, bool closed, double ds) {
  double s = 0.0;
  for (double k : DiscreteCurvature(p, closed)) s += k * k * ds;
  return s;
}

double MaxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

Polyline Offset(const Polyline& ref, const std::vector<Vec2>& normals, const std::vector<double>& alpha) {
  Polyline p(ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) p[i] = ref[i] + alpha[i] * normals[i];
  return p;
}

}  // namespace

bool MinCurvatureOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(step_m >= 0.5 && step_m <= 50.0)) return fail("step_m: outside [0.5, 50]");
  if (!(smoothing_sigma_m >= 0.0 && smoothing_sigma_m <= 500.0)) return fail("smoothing_sigma_m: outside [0, 500]");
  if (!(vehicle_width_m > 0.0 && vehicle_width_m <= 10.0)) return fail("vehicle_width_m: outside (0, 10]");
  if (!(safety_margin_m >= 0.0 && safety_margin_m <= 20.0)) return fail("safety_margin_m: outside [0, 20]");
  if (max_iterations < 1 || max_iterations > 1000) return fail("max_iterations: outside [1, 1000]");
  if (!(tolerance_m > 0.0 && tolerance_m <= 1.0)) return fail("tolerance_m: outside (0, 1]");
  if (!(trust_region_m > 0.0 && trust_region_m <= 100.0)) return fail("trust_region_m: outside (0, 100]");
  if (ipopt_print_level < 0 || ipopt_print_level > 12) return fail("ipopt_print_level: outside [0, 12]");
  return true;
}

std::string MinCurvatureResult::BriefReport() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "min-curvature: %s after %d iterations (%d Ipopt iterations); max curvature centre line %.5f, "
                "smoothed %.5f, raceline %.5f 1/m; sum kappa^2 ds %.3e -> %.3e 1/m. %s",
                status == Status::kConverged ? "converged" : (status == Status::kMaxIterations ? "iteration cap" : "FAILED"),
                iterations, ipopt_iterations, kappa_max_centre_radpm, kappa_max_reference_radpm,
                kappa_max_raceline_radpm, curvature_cost_reference, curvature_cost_raceline, message.c_str());
  return buf;
}

void CurvatureGradient(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& na, const Vec2& nb, const Vec2& nc,
                       double* kappa, double grad[3]) {
  const Vec2 d1 = 0.5 * (c - a);
  const Vec2 d2 = c - 2.0 * b + a;
  const double s = d1.squaredNorm();
  const double den = s * std::sqrt(s);
  const double k = Cross(d1, d2) / den;
  *kappa = k;
  const Vec2 dk_dd1(d2.y() / den - 3.0 * k * d1.x() / s, -d2.x() / den - 3.0 * k * d1.y() / s);
  const Vec2 dk_dd2(-d1.y() / den, d1.x() / den);
  const Vec2 dk_da = -0.5 * dk_dd1 + dk_dd2;
  const Vec2 dk_db = -2.0 * dk_dd2;
  const Vec2 dk_dc = 0.5 * dk_dd1 + dk_dd2;
  grad[0] = dk_da.dot(na);
  grad[1] = dk_db.dot(nb);
  grad[2] = dk_dc.dot(nc);
}

MinCurvatureResult OptimizeMinCurvature(const Track& track_in, const MinCurvatureOptions& o) {
  std::string err;
  if (!o.IsValid(&err)) throw std::runtime_error("min-curvature options: " + err);
  MinCurvatureResult res;
  const bool closed = track_in.closed;

  // Curvature of the input centre line at the same spacing, then smooth and resample.
  const Polyline raw = ResampleEqualSteps(track_in.ReferenceLine(), closed, o.step_m);
  res.kappa_max_centre_radpm = MaxAbs(DiscreteCurvature(raw, closed));
  const Polyline smooth = ResampleEqualSteps(SmoothGaussian(raw, closed, o.smoothing_sigma_m), closed, o.step_m);
  res.track = track_in;
  SetReferenceLine(smooth, &res.track);
  const Polyline& ref = smooth;
  const int n = static_cast<int>(ref.size());
  const double ds = PolylineLength(ref, closed) / (closed ? n : n - 1);
  std::vector<Vec2> tangents, normals;
  TangentsAndNormals(ref, closed, &tangents, &normals);
  res.kappa_max_reference_radpm = MaxAbs(DiscreteCurvature(ref, closed));
  res.curvature_cost_reference = SumSquaredCurvature(ref, closed, ds);

  // Offset bounds: the free width minus half the car and the margin on each side.
  const double keep = 0.5 * o.vehicle_width_m + o.safety_margin_m;
  std::vector<double> lb(static_cast<std::size_t>(n)), ub(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const TrackPoint& q = res.track.points[static_cast<std::size_t>(i)];
    lb[static_cast<std::size_t>(i)] = -(q.w_right_m - keep);
    ub[static_cast<std::size_t>(i)] = q.w_left_m - keep;
    if (lb[static_cast<std::size_t>(i)] > ub[static_cast<std::size_t>(i)]) {
      throw std::runtime_error(track_in.source + ": the track is narrower than the car plus margins near (" +
                               std::to_string(q.x_m) + ", " + std::to_string(q.y_m) + ") m");
    }
  }
  std::vector<double> alpha(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i) alpha[static_cast<std::size_t>(i)] = std::clamp(0.0, lb[static_cast<std::size_t>(i)], ub[static_cast<std::size_t>(i)]);

  // Hessian pattern: entry (i, i + d) for d = 0, 1, 2 (wrapping when closed), stored lower.
  Ipopt::SmartPtr<BandedQp> qp = new BandedQp();
  qp->n = n;
  std::vector<int> slot(static_cast<std::size_t>(3 * n), -1);
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d <= 2; ++d) {
      int j = i + d;
      if (j >= n) {
        if (!closed) continue;
        j -= n;
      }
      slot[static_cast<std::size_t>(3 * i + d)] = static_cast<int>(qp->rows.size());
      qp->rows.push_back(std::max(i, j));
      qp->cols.push_back(std::min(i, j));
    }
  }
  qp->h.assign(qp->rows.size(), 0.0);
  qp->g.assign(static_cast<std::size_t>(n), 0.0);
  qp->lo.assign(static_cast<std::size_t>(n), 0.0);
  qp->hi.assign(static_cast<std::size_t>(n), 0.0);

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", o.ipopt_print_level);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  // A convex QP with bounds only: Mehrotra's predictor-corrector needs far fewer iterations.
  app->Options()->SetStringValue("mehrotra_algorithm", "yes");
  app->Options()->SetNumericValue("tol", 1e-9);
  app->Options()->SetIntegerValue("max_iter", 500);
  if (app->Initialize("") != Ipopt::Solve_Succeeded) {
    res.message = "Ipopt failed to initialise";
    return res;
  }

  // Scale: curvature times 100 step lengths, so the terms are turning angles of order one.
  const double w = 100.0 * ds;
  auto slot_of = [&](int a, int b) {  // a, b circular neighbours with b = a + d
    int d = b - a;
    if (d < 0) d += n;
    return slot[static_cast<std::size_t>(3 * a + d)];
  };
  double cost = SumSquaredCurvature(Offset(ref, normals, alpha), closed, ds);
  double trust = o.trust_region_m;
  res.status = MinCurvatureResult::Status::kMaxIterations;
  for (int it = 0; it < o.max_iterations; ++it) {
    res.iterations = it + 1;
    const Polyline p = Offset(ref, normals, alpha);
    std::fill(qp->h.begin(), qp->h.end(), 0.0);
    std::fill(qp->g.begin(), qp->g.end(), 0.0);
    for (int i = 0; i < n; ++i) {
      if (!closed && (i == 0 || i == n - 1)) continue;
      const int ia = WrapIndex(i - 1, n);
      const int ic = WrapIndex(i + 1, n);
      const int idx[3] = {ia, i, ic};
      double k = 0.0, gr[3];
      CurvatureGradient(p[static_cast<std::size_t>(ia)], p[static_cast<std::size_t>(i)],
                        p[static_cast<std::size_t>(ic)], normals[static_cast<std::size_t>(ia)],
                        normals[static_cast<std::size_t>(i)], normals[static_cast<std::size_t>(ic)], &k, gr);
      for (int u = 0; u < 3; ++u) {
        qp->g[static_cast<std::size_t>(idx[u])] += 2.0 * w * w * k * gr[u];
        for (int v = u; v < 3; ++v) {
          const int s = slot_of(idx[u], idx[v]);
          qp->h[static_cast<std::size_t>(s)] += 2.0 * w * w * gr[u] * gr[v];
        }
      }
    }
    double step = 0.0;
    bool accepted = false;
    while (!accepted) {
      for (int i = 0; i < n; ++i) {
        const std::size_t si = static_cast<std::size_t>(i);
        qp->lo[si] = std::max(lb[si] - alpha[si], -trust);
        qp->hi[si] = std::min(ub[si] - alpha[si], trust);
      }
      Ipopt::ApplicationReturnStatus st;
      {
        std::lock_guard<std::mutex> lock(common::IpoptMutex());
        st = app->OptimizeTNLP(qp);
      }
      Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics();
      if (Ipopt::IsValid(stats)) res.ipopt_iterations += stats->IterationCount();
      if (st != Ipopt::Solve_Succeeded && st != Ipopt::Solved_To_Acceptable_Level) {
        res.status = MinCurvatureResult::Status::kFailed;
        res.message = "Ipopt returned status " + std::to_string(static_cast<int>(st)) + " in iteration " +
                      std::to_string(it + 1);
        return res;
      }
      std::vector<double> trial = alpha;
      step = 0.0;
      for (int i = 0; i < n; ++i) {
        const std::size_t si = static_cast<std::size_t>(i);
        trial[si] = std::clamp(alpha[si] + qp->solution[si], lb[si], ub[si]);
        step = std::max(step, std::abs(trial[si] - alpha[si]));
      }
      const double trial_cost = SumSquaredCurvature(Offset(ref, normals, trial), closed, ds);
      if (trial_cost <= cost || step < o.tolerance_m) {
        accepted = true;
        if (trial_cost <= cost) {
          alpha = trial;
          cost = trial_cost;
        }
      } else {
        trust *= 0.5;
        if (trust < o.tolerance_m) {
          accepted = true;
          step = 0.0;
        }
      }
    }
    if (step < o.tolerance_m) {
      res.status = MinCurvatureResult::Status::kConverged;
      break;
    }
  }
  res.alpha_m = alpha;
  res.path = Offset(ref, normals, alpha);
  res.kappa_radpm = DiscreteCurvature(res.path, closed);
  res.kappa_max_raceline_radpm = MaxAbs(res.kappa_radpm);
  res.curvature_cost_raceline = cost;
  if (res.message.empty()) {
    res.message = std::to_string(n) + " points at " + std::to_string(ds).substr(0, 5) + " m";
  }
  return res;
}

}  // namespace chicane::planning
