// The first-order baselines: gradient descent with a line search, and Jacobian transpose.
// Kept simple on purpose: they are the reference the faster solvers are measured against.
#include <algorithm>
#include <cmath>

#include "animkit/ik/detail.h"
#include "animkit/ik/limits.h"

namespace animkit::ik {

namespace {

/// E(q) = ½|e|² + ½|pull|² at q (FK + residuals into ws.e).
double objective(const Model& model, const Problem& problem, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                 std::vector<EffectorError>& errors) {
  forward_kinematics(model, q, ws);
  double E = effector_residuals(problem, ws, errors);
  if (problem.regularization > 0) E += detail::reference_pull(model, problem, ws, q, ws.dq_free);
  return E;
}

void first_order(const Model& model, const Problem& problem, const SolveOptions& o, Workspace& ws, Eigen::Ref<Eigen::VectorXd> q,
                 Result& result, bool transpose) {
  detail::begin(model, problem, ws, q, result);
  detail::Budget budget;
  budget.budget_us = o.time_budget_us;
  const int m = ws.rows, n = model.nv;
  std::vector<EffectorError>& errors = result.errors;
  Random rng(o.seed);
  ws.q_start = q;
  ws.q_best = q;
  double best = std::numeric_limits<double>::infinity();
  bool done = false;
  for (int attempt = 0; attempt <= o.max_restarts && !done; ++attempt) {
    if (attempt > 0) {
      if (budget.expired()) break;
      random_configuration(model, rng, ws.q_start, ws.locked, q);
      ++result.restarts;
    }
    double E = objective(model, problem, ws, q, errors);
    double alpha = o.step_size;  // gradient descent: carried between iterations, grown after success
    int slow = 0;
    for (int it = 0; it < o.max_iterations; ++it) {
      const double Ee = 0.5 * ws.e.head(m).squaredNorm();
      if (Ee < best) {
        best = Ee;
        ws.q_best = q;
      }
      if (detail::converged(problem, o, errors)) {
        done = true;
        break;
      }
      ++result.iterations;
      // Descent direction d = −∇E = Jᵀe + pull, projected: no push through an active bound.
      detail::weighted_jacobian(model, problem, ws);
      ws.g.noalias() = ws.J.topRows(m).transpose() * ws.e.head(m);
      if (problem.regularization > 0) ws.g += problem.regularization * ws.dq_free;
      for (int v = 0; v < n; ++v)
        if (ws.locked[v] || detail::pushes_out(model, q, v, ws.g[v])) ws.g[v] = 0;
      const double gg = ws.g.squaredNorm();
      if (!(gg > 1e-300)) break;  // stationary (or every coordinate blocked)
      double step;
      if (transpose) {
        // Buss: the α minimising |e − α J Jᵀe|² for the linearised error.
        ws.b.head(m).noalias() = ws.J.topRows(m) * ws.g;
        const double jj = ws.b.head(m).squaredNorm();
        step = jj > 0 ? ws.e.head(m).dot(ws.b.head(m)) / jj : 0;
      } else {
        step = alpha > 0 ? alpha * 2 : 1 / std::max(ws.J.squaredNorm(), 1e-12);
      }
      // Backtracking (Armijo) line search, each trial projected onto the limits.
      bool accepted = false;
      for (int ls = 0; ls < 30; ++ls) {
        ws.dq = step * ws.g;
        const double big = ws.dq.cwiseAbs().maxCoeff();
        if (big > 1) {  // no joint turns more than a radian per step
          step /= big;
          ws.dq = step * ws.g;
        }
        integrate(model, q, ws.dq, ws.q_trial);
        project_to_limits(model, ws.q_trial);
        std::swap(ws.e, ws.e_trial);
        const double Et = objective(model, problem, ws, ws.q_trial, errors);
        if (Et <= E - 1e-4 * step * gg) {
          slow = (E - Et) < 1e-3 * E ? slow + 1 : 0;
          q = ws.q_trial;
          E = Et;
          accepted = true;
          break;
        }
        std::swap(ws.e, ws.e_trial);
        step *= 0.5;
      }
      if (!transpose) alpha = step;
      if (!accepted) {
        objective(model, problem, ws, q, errors);  // residuals back at q
        break;
      }
      if (slow >= 20 && attempt < o.max_restarts) break;
      if (budget.expired()) break;
    }
    if (!done) {
      forward_kinematics(model, q, ws);
      const double Ee = effector_residuals(problem, ws, errors);
      if (Ee < best) {
        best = Ee;
        ws.q_best = q;
      }
      if (detail::converged(problem, o, errors)) done = true;
    } else {
      ws.q_best = q;
    }
    if (budget.expired()) break;
  }
  q = ws.q_best;
  detail::finish(model, problem, o, ws, q, result);
}

}  // namespace

void solve_gradient_descent(const Model& model, const Problem& problem, const SolveOptions& o, Workspace& ws,
                            Eigen::Ref<Eigen::VectorXd> q, Result& result) {
  first_order(model, problem, o, ws, q, result, false);
}

void solve_jacobian_transpose(const Model& model, const Problem& problem, const SolveOptions& o, Workspace& ws,
                              Eigen::Ref<Eigen::VectorXd> q, Result& result) {
  first_order(model, problem, o, ws, q, result, true);
}

}  // namespace animkit::ik
