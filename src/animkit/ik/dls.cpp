// Damped least squares (Levenberg–Marquardt) with joint limits by projection + active set.
#include <algorithm>
#include <cmath>

#include "animkit/ik/detail.h"
#include "animkit/ik/limits.h"

namespace animkit::ik {

namespace detail {

void weighted_jacobian(const Model& model, const Problem& problem, Workspace& ws) {
  ws.J.setZero();
  for (size_t i = 0; i < problem.effectors.size(); ++i) {
    const Effector& ef = problem.effectors[i];
    const int r = ws.effector_rows[i];
    const double wp = std::sqrt(ef.position_weight), wo = std::sqrt(ef.orientation_weight);
    const Eigen::Vector3d x = effector_position(ws, ef);
    for (int j = ef.joint; j >= 0; j = model.joints[j].parent) {
      const Joint& jt = model.joints[j];
      for (int v = jt.iv; v < jt.iv + jt.nv; ++v) {
        if (ws.locked[v]) continue;
        Eigen::Vector3d a, o;
        bool rot;
        dof_axis(model, ws, v, a, o, rot);
        int row = r;
        if (ef.use_position) {
          ws.J.col(v).segment<3>(row) = wp * (rot ? Eigen::Vector3d(a.cross(x - o)) : a);
          row += 3;
        }
        if (ef.use_orientation) {
          if (rot) ws.J.col(v).segment<3>(row) = wo * a;
        }
      }
    }
  }
}

double reference_pull(const Model& model, const Problem& problem, const Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                      Eigen::Ref<Eigen::VectorXd> out) {
  if (problem.regularization <= 0) {
    out.setZero();
    return 0;
  }
  difference(model, q, reference(model, problem), out);
  for (int v = 0; v < model.nv; ++v)
    if (ws.locked[v]) out[v] = 0;
  out *= problem.regularization;
  return 0.5 * out.squaredNorm();
}

}  // namespace detail

namespace {

/// One damped step for the current ws.J / ws.e into ws.dq, using the smaller normal system:
/// m ≤ n: (JJᵀ + λI) y = e, dq = Jᵀy;  else (JᵀJ + λI) dq = Jᵀe.
/// The m ≤ n case with m known at compile time (one effector: 3 or 6 rows), where fixed-size
/// Eigen types make the solve several times cheaper than the dynamic path.
template <int M>
void damped_step_fixed(Workspace& ws, double lambda) {
  const auto J = ws.J.topRows<M>();
  Eigen::Matrix<double, M, M> A = J.lazyProduct(J.transpose());
  A.diagonal().array() += lambda;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(A);
  const Eigen::Matrix<double, M, 1> y = llt.solve(ws.e.head<M>());
  ws.dq.noalias() = J.transpose() * y;
}

void damped_step(Workspace& ws, int m, int n, double lambda, bool keep_factor) {
  const auto J = ws.J.topRows(m);
  if (!keep_factor && m == 6 && n >= 6) return damped_step_fixed<6>(ws, lambda);
  if (!keep_factor && m == 3 && n >= 3) return damped_step_fixed<3>(ws, lambda);
  if (m <= n) {
    ws.A.topLeftCorner(m, m).noalias() = J * J.transpose();
    ws.A.topLeftCorner(m, m).diagonal().array() += lambda;
    ws.llt.compute(ws.A.topLeftCorner(m, m));
    ws.b.head(m) = ws.llt.solve(ws.e.head(m));
    ws.dq.noalias() = J.transpose() * ws.b.head(m);
  } else {
    ws.A.noalias() = J.transpose() * J;
    ws.A.diagonal().array() += lambda;
    ws.llt.compute(ws.A);
    ws.b.head(n).noalias() = J.transpose() * ws.e.head(m);
    ws.dq = ws.llt.solve(ws.b.head(n));
  }
}

/// The null-space part of a pull z: z − J⁺_λ J z (with the factorisation damped_step left).
void add_null_space(Workspace& ws, int m, int n) {
  const auto J = ws.J.topRows(m);
  if (m <= n) {
    ws.b.head(m).noalias() = J * ws.g;
    ws.b.head(m) = ws.llt.solve(ws.b.head(m));
    ws.dq += ws.g;
    ws.dq.noalias() -= J.transpose() * ws.b.head(m);
  } else {
    ws.b.head(n).noalias() = J.transpose() * (J * ws.g);
    ws.dq += ws.g - ws.llt.solve(ws.b.head(n));
  }
}

}  // namespace

void solve_dls(const Model& model, const Problem& problem, const SolveOptions& o, Workspace& ws, Eigen::Ref<Eigen::VectorXd> q,
               Result& result) {
  detail::begin(model, problem, ws, q, result);
  detail::Budget budget;
  budget.budget_us = o.time_budget_us;
  const int m = ws.rows, n = model.nv;
  std::vector<EffectorError>& errors = result.errors;
  Random rng(o.seed);
  ws.q_start = q;
  ws.q_best = q;
  double best_cost = std::numeric_limits<double>::infinity();
  bool done = false;
  const bool pull = problem.regularization > 0;

  for (int attempt = 0; attempt <= o.max_restarts && !done; ++attempt) {
    if (attempt > 0) {
      if (budget.expired()) break;
      random_configuration(model, rng, ws.q_start, ws.locked, q);
      ++result.restarts;
    }
    forward_kinematics(model, q, ws);
    double cost = effector_residuals(problem, ws, errors);
    if (cost < best_cost) {
      best_cost = cost;
      ws.q_best = q;
    }
    if (detail::converged(problem, o, errors)) {
      ws.q_best = q;
      done = true;
      break;
    }
    double lambda = o.initial_damping, mu = 1;
    bool need_jacobian = true, use_pull = pull;
    int slow = 0;
    for (int it = 0; it < o.max_iterations; ++it) {
      ++result.iterations;
      if (need_jacobian) {
        detail::weighted_jacobian(model, problem, ws);
        // Damping relative to the Jacobian's scale (mean diagonal of JᵀJ), so λ means the
        // same for a robot in metres and a character in centimetres.
        mu = std::max(ws.J.squaredNorm() / std::max(1, n), 1e-300);
        if (pull) detail::reference_pull(model, problem, ws, q, ws.g);
        // Active set: a coordinate at a bound whose steepest-descent direction points out of
        // the box is frozen, so the others compensate in the re-solve.
        std::copy(ws.locked.begin(), ws.locked.end(), ws.frozen.begin());
        ws.dq_free.noalias() = ws.J.transpose() * ws.e;
        for (int v = 0; v < n; ++v)
          if (!ws.frozen[v] && detail::pushes_out(model, q, v, ws.dq_free[v])) {
            ws.frozen[v] = 1;
            ws.J.col(v).setZero();
          }
        need_jacobian = false;
      }
      for (int pass = 0; pass < 4; ++pass) {
        damped_step(ws, m, n, lambda * mu, use_pull);
        bool more = false;
        for (int v = 0; v < n; ++v)
          if (!ws.frozen[v] && detail::pushes_out(model, q, v, ws.dq[v])) {
            ws.frozen[v] = 1;
            ws.J.col(v).setZero();
            more = true;
          }
        if (!more) break;
      }
      if (use_pull) {
        for (int v = 0; v < n; ++v)
          if (ws.frozen[v]) ws.g[v] = 0;
        add_null_space(ws, m, n);
      }
      if (!ws.dq.allFinite()) {  // a singular solve: treat as a failed step
        lambda *= 10;
        if (lambda > o.max_damping) break;
        continue;
      }
      // Trust region on the angles: no joint turns more than a radian per step (the
      // linearisation means nothing beyond that, and LM would reject it anyway).
      const double big = ws.dq.cwiseAbs().maxCoeff();
      if (big > 1) ws.dq *= 1 / big;
      if (big < 1e-15) break;  // nothing moves: stalled
      integrate(model, q, ws.dq, ws.q_trial);
      project_to_limits(model, ws.q_trial);
      forward_kinematics(model, ws.q_trial, ws);
      std::swap(ws.e, ws.e_trial);
      const double cost_trial = effector_residuals(problem, ws, errors);
      if (cost_trial < cost || (use_pull && cost_trial <= cost * (1 + 1e-9) + 1e-300)) {
        const double gain = cost > 0 ? (cost - cost_trial) / cost : 0;
        q = ws.q_trial;
        cost = cost_trial;
        lambda = std::max(lambda * 0.1, o.min_damping);
        need_jacobian = true;
        if (cost < best_cost) {
          best_cost = cost;
          ws.q_best = q;
        }
        if (detail::converged(problem, o, errors)) {
          ws.q_best = q;
          done = true;
          break;
        }
        slow = gain < 1e-3 ? slow + 1 : 0;
        if (slow >= 6 && attempt < o.max_restarts) break;  // crawling into a local minimum: restart
      } else {
        std::swap(ws.e, ws.e_trial);  // keep the residual at q
        use_pull = false;             // retry without the null-space term first
        lambda *= 10;
        if (lambda > o.max_damping) break;
      }
      if (budget.expired()) break;
    }
    if (budget.expired()) break;
  }
  q = ws.q_best;
  detail::finish(model, problem, o, ws, q, result);
}

}  // namespace animkit::ik
