#pragma once
// The IK solvers, all behind one interface: model (static), problem (targets), options,
// workspace (reused buffers: no allocation per solve once warm) and the configuration q, which
// holds the start on entry and the answer on return. Every solver projects onto the joint
// limits, so the answer always respects them, and never returns NaN: on a failed solve q is
// the best configuration seen and Result says how far it is from each target.
//
//   ik::Model model = ik::model_from_chain(chain);            // or model_from_skeleton()
//   ik::Problem problem;  problem.effectors.push_back({.joint = model.find("tip"), ...});
//   ik::Workspace ws;  ik::Result result;  Eigen::VectorXd q = model.neutral;
//   ik::solve(model, problem, {}, ws, q, result);              // damped least squares
//
// Bad input (an effector on no joint, NaN/infinite targets or weights, q of the wrong size,
// a locked joint outside its limits) throws animkit::InputError naming the offending field.
#include "animkit/ik/kinematics.h"
#include "animkit/ik/model.h"
#include "animkit/ik/problem.h"

namespace animkit::ik {

/// Runs options.solver.
void solve(const Model& model, const Problem& problem, const SolveOptions& options, Workspace& ws,
           Eigen::Ref<Eigen::VectorXd> q, Result& result);
inline Result solve(const Model& model, const Problem& problem, const SolveOptions& options, Workspace& ws,
                    Eigen::Ref<Eigen::VectorXd> q) {
  Result r;
  solve(model, problem, options, ws, q, r);
  return r;
}

/// Levenberg–Marquardt / damped least squares: analytic Jacobian, adaptive damping (λ shrinks
/// after a successful step and grows after a failed one), joint limits by projection plus an
/// active set (joints at a limit whose step points outward are frozen and the step re-solved),
/// early exit on convergence, random restarts (options.max_restarts, options.time_budget_us)
/// when stalled (with restarts allowed, an attempt that crawls or has not cut its cost a
/// hundredfold after 5 iterations is abandoned for a fresh start). problem.regularization
/// pulls towards the reference in the null space of the targets (a gain per iteration in
/// [0, 1]), so it never costs accuracy.
void solve_dls(const Model& model, const Problem& problem, const SolveOptions& options, Workspace& ws,
               Eigen::Ref<Eigen::VectorXd> q, Result& result);

/// Jacobian transpose: Δq = α Jᵀe with Buss's α = ⟨e, JJᵀe⟩ / |JJᵀe|², halved until the
/// error drops.
void solve_jacobian_transpose(const Model& model, const Problem& problem, const SolveOptions& options, Workspace& ws,
                              Eigen::Ref<Eigen::VectorXd> q, Result& result);

/// The textbook baseline: gradient descent on E(q) = ½ Σ w |target − x(q)|² (+ ½ w_reg
/// |q ⊖ q_ref|²) with the analytic gradient −Jᵀe and a backtracking (Armijo) line search.
void solve_gradient_descent(const Model& model, const Problem& problem, const SolveOptions& options, Workspace& ws,
                            Eigen::Ref<Eigen::VectorXd> q, Result& result);

/// Cyclic coordinate descent: sweeps from the effectors towards the root; each joint takes the
/// closed-form best rotation for the effectors below it (hinge: one angle; ball: the Kabsch
/// rotation, biased towards no motion), then is projected onto its limits.
void solve_ccd(const Model& model, const Problem& problem, const SolveOptions& options, Workspace& ws,
               Eigen::Ref<Eigen::VectorXd> q, Result& result);

/// FABRIK (Aristidou & Lasenby): forward and backward reaching on the joint positions of each
/// effector's chain, then the joints are rotated (with their axes and limits) to follow the
/// points. Position targets; an orientation target turns the effector's own joint at the end.
void solve_fabrik(const Model& model, const Problem& problem, const SolveOptions& options, Workspace& ws,
                  Eigen::Ref<Eigen::VectorXd> q, Result& result);

/// Analytic two-bone IK for each position effector: the end point, the nearest movable
/// ancestor (the middle joint, ball or hinge) and the next one (the root, a ball or free
/// joint). Exact (law of cosines), branch-free clamping of the reach to [|l1 − l2|, l1 + l2];
/// options.pole (if non-zero) sets the bend plane, else the current bend plane is kept. An
/// orientation target turns the effector's joint (if it is a ball) to match.
void solve_two_bone(const Model& model, const Problem& problem, const SolveOptions& options, Workspace& ws,
                    Eigen::Ref<Eigen::VectorXd> q, Result& result);

/// Throws InputError for a problem the model cannot take (see the header comment).
void validate_problem(const Model& model, const Problem& problem, const Eigen::Ref<const Eigen::VectorXd>& q);

}  // namespace animkit::ik
