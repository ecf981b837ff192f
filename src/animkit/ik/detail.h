#pragma once
// Pieces every solver shares (internal to the ik module): set-up and validation, the time
// budget, convergence, and the final status with the reach test.
#include <chrono>
#include <limits>

#include "animkit/ik/kinematics_internal.h"
#include "animkit/ik/solve.h"

namespace animkit::ik::detail {

struct Budget {
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  double budget_us = 0;
  bool expired() const {
    return budget_us > 0 &&
           std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count() >= budget_us;
  }
};

/// Validates, sizes the workspace, fills ws.locked, projects q onto the limits, resets result.
void begin(const Model& model, const Problem& problem, Workspace& ws, Eigen::Ref<Eigen::VectorXd> q, Result& result);

inline bool converged(const Problem& problem, const SolveOptions& o, const std::vector<EffectorError>& errors) {
  for (size_t i = 0; i < errors.size(); ++i) {
    if (problem.effectors[i].use_position && !(errors[i].position <= o.position_tolerance)) return false;
    if (problem.effectors[i].use_orientation && !(errors[i].orientation <= o.orientation_tolerance)) return false;
  }
  return true;
}

/// FK at q, the per-effector errors, cost and status (converged / unreachable / stalled).
/// `current`: ws already holds the FK and residuals at q (and result.errors its errors).
void finish(const Model& model, const Problem& problem, const SolveOptions& options, Workspace& ws,
            const Eigen::Ref<const Eigen::VectorXd>& q, Result& result, bool current = false);

/// The best configuration seen over every attempt of a solve (kept in ws.q_best).
struct Best {
  Workspace& ws;
  double cost = std::numeric_limits<double>::infinity();
  void offer(const Eigen::Ref<const Eigen::VectorXd>& q, double c) {
    if (c < cost) {
      cost = c;
      ws.q_best = q;
    }
  }
};

/// The restart loop every iterative solver shares (after begin()): attempts — the first from q,
/// each further one (up to options.max_restarts, while the time budget lasts) from a random
/// configuration inside the limits, locked joints kept — until one converges; then q gets the
/// converged configuration or the best one seen, and finish() fills the result.
/// `attempt(q, budget, best)` runs one attempt in place on q, offers its iterates to `best` and
/// returns true when it converged (q is then the answer, and ws holds its FK and residuals).
template <class Attempt>
void run_attempts(const Model& model, const Problem& problem, const SolveOptions& o, Workspace& ws,
                  Eigen::Ref<Eigen::VectorXd> q, Result& result, Attempt&& attempt) {
  Budget budget;
  budget.budget_us = o.time_budget_us;
  Random rng(o.seed);
  ws.q_start = q;
  ws.q_best = q;
  Best best{ws};
  for (int a = 0; a <= o.max_restarts; ++a) {
    if (a > 0) {
      if (budget.expired()) break;
      random_configuration(model, rng, ws.q_start, ws.locked, q);
      ++result.restarts;
    }
    if (attempt(q, budget, best)) {  // the FK and residuals in ws are at q
      finish(model, problem, o, ws, q, result, true);
      return;
    }
    if (budget.expired()) break;
  }
  q = ws.q_best;
  finish(model, problem, o, ws, q, result);
}

/// The reference configuration (problem.reference or the model's neutral pose).
inline const Eigen::VectorXd& reference(const Model& model, const Problem& problem) {
  return problem.reference.size() ? problem.reference : model.neutral;
}

/// ws.J: the weighted Jacobian of every effector's residual rows (after forward_kinematics),
/// columns of locked coordinates zero.
void weighted_jacobian(const Model& model, const Problem& problem, Workspace& ws);

/// ½ gain² |q_ref ⊖ q|² over the free coordinates, and the pull direction gain·(q_ref ⊖ q)
/// into `out` (zero where locked).
double reference_pull(const Model& model, const Problem& problem, const Workspace& ws,
                      const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> out);

/// Vector pairs (a → b, weight) about a pivot, for the closed-form joint updates of CCD/FABRIK.
struct Pair {
  Eigen::Vector3d a, b;
  double w;
};

/// Angle about the unit axis h minimising Σ w |Rot(h, θ) a − b|².
double best_hinge_angle(const Eigen::Vector3d& h, const Pair* pairs, int count);

/// World rotation Q minimising Σ w |Q a − b|², biased slightly towards the identity so a single
/// pair gives the minimal (twist-free) rotation (Kabsch with a small identity term).
Eigen::Matrix3d best_rotation(const Pair* pairs, int count);

/// Turns joint j (ball or free, after forward_kinematics) by the world rotation Q about its
/// pivot, projected onto its limits: q_rot ← project(q_rot · R_jᵀ Q R_j).
void rotate_ball_joint(const Model& model, const Workspace& ws, int j, const Eigen::Matrix3d& Q,
                       Eigen::Ref<Eigen::VectorXd> q);

/// True if the tangent coordinate v is at a box bound and `step` pushes it further out.
inline bool pushes_out(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q, int v, double step) {
  const int iq = model.dof_qindex[v];
  if (iq < 0) return false;
  const double tol = 1e-12 * (1 + std::abs(q[iq]));
  return (step < 0 && q[iq] <= model.dof_lower[v] + tol) || (step > 0 && q[iq] >= model.dof_upper[v] - tol);
}

}  // namespace animkit::ik::detail
