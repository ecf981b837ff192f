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

void first_order(const Model& model, const Problem& problem, const SolveOptions& o, Workspace& ws,
                 Eigen::Ref<Eigen::VectorXd> q, Result& result, bool transpose) {
  detail::begin(model, problem, ws, q, result);
  const int m = ws.rows, n = model.nv;
  std::vector<EffectorError>& errors = result.errors;
  auto attempt = [&](Eigen::Ref<Eigen::VectorXd> q, const detail::Budget& budget, detail::Best& best) {
    double E = objective(model, problem, ws, q, errors);
    double alpha = o.step_size;  // gradient descent: carried between iterations, grown after success
    int slow = 0;
    for (int it = 0; it < o.max_iterations; ++it) {
      best.offer(q, 0.5 * ws.e.head(m).squaredNorm());
      if (detail::converged(problem, o, errors)) return true;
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
      if (slow >= 20 && o.max_restarts > result.restarts) break;
      if (budget.expired()) break;
    }
    forward_kinematics(model, q, ws);
    best.offer(q, effector_residuals(problem, ws, errors));
    return detail::converged(problem, o, errors);
  };
  detail::run_attempts(model, problem, o, ws, q, result, attempt);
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
