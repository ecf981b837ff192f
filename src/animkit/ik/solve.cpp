#include "animkit/ik/solve.h"

#include <cmath>
#include <limits>
#include <string>

#include "animkit/core/error.h"
#include "animkit/ik/detail.h"
#include "animkit/ik/limits.h"

namespace animkit::ik {

const char* to_string(Solver s) {
  switch (s) {
    case Solver::DampedLeastSquares: return "dls";
    case Solver::JacobianTranspose: return "jt";
    case Solver::GradientDescent: return "gd";
    case Solver::CCD: return "ccd";
    case Solver::FABRIK: return "fabrik";
    case Solver::TwoBone: return "two-bone";
  }
  return "?";
}

bool parse_solver(const std::string& name, Solver& out) {
  for (Solver s : {Solver::DampedLeastSquares, Solver::JacobianTranspose, Solver::GradientDescent, Solver::CCD,
                   Solver::FABRIK, Solver::TwoBone})
    if (name == to_string(s)) {
      out = s;
      return true;
    }
  return false;
}

const char* to_string(Status s) {
  switch (s) {
    case Status::Converged: return "converged";
    case Status::Stalled: return "stalled";
    case Status::Unreachable: return "unreachable";
  }
  return "?";
}

void validate_problem(const Model& model, const Problem& problem, const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (q.size() != model.nq)
    throw InputError("", "configuration",
                     "has " + std::to_string(q.size()) + " values, the model needs " + std::to_string(model.nq));
  if (!q.allFinite()) throw InputError("", "configuration", "contains NaN or infinite values");
  for (size_t i = 0; i < problem.effectors.size(); ++i) {
    const Effector& e = problem.effectors[i];
    // Messages are built only when thrown: a valid problem costs no allocation here.
    auto where = [&] { return "effectors[" + std::to_string(i) + "]"; };
    auto named = [&] { return where() + " (" + model.joints[e.joint].name + ")"; };
    if (e.joint < 0 || e.joint >= model.size())
      throw InputError("", where(),
                       "joint index " + std::to_string(e.joint) + " is not in the model (" +
                           std::to_string(model.size()) + " joints)");
    if (!e.use_position && !e.use_orientation)
      throw InputError("", named(), "has neither a position nor an orientation target");
    if (!e.point.allFinite()) throw InputError("", named(), "point is not finite");
    if (e.use_position && !e.target_position.allFinite())
      throw InputError("", named(), "target position is NaN or infinite");
    if (e.use_orientation) {
      if (!e.target_orientation.coeffs().allFinite())
        throw InputError("", named(), "target orientation is NaN or infinite");
      if (std::abs(e.target_orientation.norm() - 1) > 1e-6)
        throw InputError("", named(), "target orientation is not a unit quaternion");
    }
    if (!(std::isfinite(e.position_weight) && e.position_weight >= 0 && std::isfinite(e.orientation_weight) &&
          e.orientation_weight >= 0))
      throw InputError("", named(), "weights must be finite and ≥ 0");
  }
  if (!(std::isfinite(problem.regularization) && problem.regularization >= 0))
    throw InputError("", "regularization", "must be finite and ≥ 0");
  if (problem.reference.size() && (problem.reference.size() != model.nq || !problem.reference.allFinite()))
    throw InputError("", "reference", "must have " + std::to_string(model.nq) + " finite values");
  for (size_t i = 0; i < problem.locked.size(); ++i) {
    const int j = problem.locked[i];
    auto where = [&] { return "locked[" + std::to_string(i) + "]"; };
    if (j < 0 || j >= model.size())
      throw InputError("", where(), "joint index " + std::to_string(j) + " is not in the model");
    // A joint held at a value its limits forbid: the two requests contradict each other.
    const Joint& jt = model.joints[j];
    bool ok = true;
    if (jt.type == JointType::Hinge || jt.type == JointType::Slide) ok = q[jt.iq] >= jt.lower && q[jt.iq] <= jt.upper;
    if (jt.type == JointType::Ball)
      ok = ball_within_limits(Eigen::Quaterniond(q[jt.iq + 3], q[jt.iq], q[jt.iq + 1], q[jt.iq + 2]), jt.ball, 1e-9);
    if (!ok) throw InputError("", where() + " (" + jt.name + ")", "is locked at a value outside its limits");
  }
}

namespace detail {

void begin(const Model& model, const Problem& problem, Workspace& ws, Eigen::Ref<Eigen::VectorXd> q, Result& result) {
  validate_problem(model, problem, q);
  ws.prepare(model, problem);
  for (int j : problem.locked)
    for (int v = model.joints[j].iv; v < model.joints[j].iv + model.joints[j].nv; ++v) ws.locked[v] = 1;
  project_to_limits(model, q);
  result.errors.resize(problem.effectors.size());
  result.iterations = 0;
  result.restarts = 0;
  result.status = Status::Stalled;
  result.cost = 0;
}

void finish(const Model& model, const Problem& problem, const SolveOptions& options, Workspace& ws,
            const Eigen::Ref<const Eigen::VectorXd>& q, Result& result, bool current) {
  if (current) {
    result.cost = 0.5 * ws.e.head(ws.rows).squaredNorm();
  } else {
    forward_kinematics(model, q, ws);
    result.cost = effector_residuals(problem, ws, result.errors);
  }
  if (converged(problem, options, result.errors)) {
    result.status = Status::Converged;
    return;
  }
  // Reach test: from the pivot of the topmost movable joint on the effector's path, the point
  // can be no farther than the sum of the segment lengths below it (translations: unbounded).
  for (size_t i = 0; i < problem.effectors.size(); ++i) {
    const Effector& e = problem.effectors[i];
    if (!e.use_position || result.errors[i].position <= options.position_tolerance) continue;
    Eigen::Vector3d prev = effector_position(ws, e);
    double reach = 0, reach_at_base = 0;
    Eigen::Vector3d base = prev;
    bool unbounded = false;
    for (int j = e.joint; j >= 0; j = model.joints[j].parent) {
      reach += (ws.p[j] - prev).norm();
      prev = ws.p[j];
      const Joint& jt = model.joints[j];
      const bool movable = jt.nv > 0 && !ws.locked[jt.iv];
      if (!movable) continue;
      if (jt.type == JointType::Slide || jt.type == JointType::Free) unbounded = true;
      base = ws.p[j];
      reach_at_base = reach;
    }
    if (!unbounded && (e.target_position - base).norm() > reach_at_base + options.position_tolerance) {
      result.status = Status::Unreachable;
      return;
    }
  }
  result.status = Status::Stalled;
}

}  // namespace detail

void solve(const Model& model, const Problem& problem, const SolveOptions& options, Workspace& ws,
           Eigen::Ref<Eigen::VectorXd> q, Result& result) {
  switch (options.solver) {
    case Solver::DampedLeastSquares: return solve_dls(model, problem, options, ws, q, result);
    case Solver::JacobianTranspose: return solve_jacobian_transpose(model, problem, options, ws, q, result);
    case Solver::GradientDescent: return solve_gradient_descent(model, problem, options, ws, q, result);
    case Solver::CCD: return solve_ccd(model, problem, options, ws, q, result);
    case Solver::FABRIK: return solve_fabrik(model, problem, options, ws, q, result);
    case Solver::TwoBone: return solve_two_bone(model, problem, options, ws, q, result);
  }
}

}  // namespace animkit::ik
