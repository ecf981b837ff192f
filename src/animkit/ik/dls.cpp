// Damped least squares (Levenberg–Marquardt) with joint limits by projection + active set.
//
// The iteration works on a compact Jacobian: only the tangent coordinates that move some
// effector and are not locked are columns. With one effector (3 or 6 residual rows, the usual
// case: a hand, a foot, a robot's flange) the row count is a compile-time constant, so the
// normal matrix JJᵀ + λI is a fixed-size 3×3 or 6×6 (built column by column as rank-1
// updates, factorised by a fixed-size Cholesky): the cost per iteration is then one FK, one
// pass over the path for the Jacobian and O(n) arithmetic, with no allocation.
#include <algorithm>
#include <cmath>
#include <limits>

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

double reference_pull(const Model& model, const Problem& problem, const Workspace& ws,
                      const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> out) {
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

// Restart heuristics (only when restarts are allowed): an attempt is abandoned when it crawls
// (kSlowSteps accepted steps in a row each gaining less than kSlowGain of the cost) or when,
// after kCheckIteration iterations, the cost is still above kCheckFraction of where it
// started: on the benchmark chains such attempts almost never converge, and a fresh random
// start is cheaper than finishing them.
constexpr double kSlowGain = 3e-2;
constexpr int kSlowSteps = 3;
constexpr int kCheckIteration = 5;
constexpr double kCheckFraction = 1e-2;

/// The columns of the compact Jacobian: every free tangent coordinate on some effector's path.
void collect_active(const Model& model, const Problem& problem, Workspace& ws) {
  ws.dof_col.assign(model.nv, -1);
  for (const Effector& ef : problem.effectors)
    for (int j = ef.joint; j >= 0; j = model.joints[j].parent)
      for (int v = model.joints[j].iv; v < model.joints[j].iv + model.joints[j].nv; ++v)
        if (!ws.locked[v]) ws.dof_col[v] = 0;
  ws.active.clear();
  for (int v = 0; v < model.nv; ++v)
    if (ws.dof_col[v] == 0) {
      ws.dof_col[v] = static_cast<int>(ws.active.size());
      ws.active.push_back(v);
    }
  const int na = static_cast<int>(ws.active.size()), m = ws.rows;
  if (ws.Jc.size() != m * na) ws.Jc.resize(m * na);
  for (Eigen::VectorXd* v : {&ws.dqc, &ws.gc})
    if (v->size() != na) v->resize(na);
  if (ws.Jdq.size() != m) ws.Jdq.resize(m);
  const int k = std::min(m, na);
  if (ws.A.rows() != k) ws.A.resize(k, k);
  if (ws.llt.matrixLLT().rows() != k) ws.llt = Eigen::LLT<Eigen::MatrixXd>(k);
  ws.frozen.assign(na, 0);
}

/// Cholesky factorisation A = LLᵀ of a small symmetric positive definite M×M matrix (lower
/// triangle read), with loops the compiler unrolls: a fraction of Eigen's general LLT's cost
/// at 3×3 and 6×6.
template <int M>
struct SmallCholesky {
  double L[M][M];
  double inv_diag[M];

  bool compute(const double (&A)[M][M]) {
    for (int j = 0; j < M; ++j) {
      double d = A[j][j];
      for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
      if (!(d > 0)) return false;
      const double ljj = std::sqrt(d);
      inv_diag[j] = 1 / ljj;
      for (int i = j + 1; i < M; ++i) {
        double v = A[i][j];
        for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k];
        L[i][j] = v * inv_diag[j];
      }
      L[j][j] = ljj;
    }
    return true;
  }

  template <class V>
  Eigen::Matrix<double, M, 1> solve(const V& b) const {
    Eigen::Matrix<double, M, 1> y;
    for (int i = 0; i < M; ++i) {
      double v = b[i];
      for (int k = 0; k < i; ++k) v -= L[i][k] * y[k];
      y[i] = v * inv_diag[i];
    }
    for (int i = M - 1; i >= 0; --i) {
      double v = y[i];
      for (int k = i + 1; k < M; ++k) v -= L[k][i] * y[k];
      y[i] = v * inv_diag[i];
    }
    return y;
  }
};

/// One Levenberg–Marquardt attempt with M residual rows (3 or 6 for one effector, known at
/// compile time, or Eigen::Dynamic).
template <int M>
class Lm {
 public:
  using JMap = Eigen::Map<Eigen::Matrix<double, M, Eigen::Dynamic>>;
  using RowVec = Eigen::Matrix<double, M, 1>;

  Lm(const Model& model, const Problem& problem, const SolveOptions& o, Workspace& ws, Result& result)
      : model_(model),
        problem_(problem),
        o_(o),
        ws_(ws),
        result_(result),
        m_(ws.rows),
        na_(static_cast<int>(ws.active.size())),
        J_(ws.Jc.data(), ws.rows, na_),
        rows_form_(m_ <= na_) {}

  bool attempt(Eigen::Ref<Eigen::VectorXd> q, const detail::Budget& budget, detail::Best& best) {
    Workspace& ws = ws_;
    std::vector<EffectorError>& errors = result_.errors;
    const bool pull = problem_.regularization > 0;
    forward_kinematics(model_, q, ws);
    double cost = effector_residuals(problem_, ws, errors);
    best.offer(q, cost);
    if (detail::converged(problem_, o_, errors)) return true;
    if (na_ == 0) return false;
    double lambda = o_.initial_damping, mu = 1;
    const double cost0 = cost;
    bool need_jacobian = true, use_pull = pull;
    int slow = 0;
    for (int it = 0; it < o_.max_iterations; ++it) {
      ++result_.iterations;
      if (need_jacobian) {
        jacobian();
        // Damping relative to the Jacobian's scale (mean diagonal of JᵀJ), so λ means the
        // same for a robot in metres and a character in centimetres.
        mu = std::max(J_.squaredNorm() / na_, 1e-300);
        if (pull) {
          detail::reference_pull(model_, problem_, ws, q, ws.g);
          for (int c = 0; c < na_; ++c) ws.gc[c] = ws.g[ws.active[c]];
        }
        // Active set: a coordinate at a bound whose steepest-descent direction points out of
        // the box is frozen, so the others compensate in the re-solve.
        std::fill(ws.frozen.begin(), ws.frozen.end(), 0);
        ws.dqc.noalias() = J_.transpose() * residual();
        freeze_outward(q);
        need_jacobian = false;
      }
      for (int pass = 0; pass < 4; ++pass) {
        damped_step(lambda * mu);
        if (!freeze_outward(q)) break;
      }
      if (use_pull) {
        for (int c = 0; c < na_; ++c)
          if (ws.frozen[c]) ws.gc[c] = 0;
        add_null_space();
      }
      if (!ws.dqc.allFinite()) {  // a singular solve: treat as a failed step
        lambda *= 10;
        if (lambda > o_.max_damping) break;
        continue;
      }
      // Trust region on the angles: no joint turns more than a radian per step (the
      // linearisation means nothing beyond that, and LM would reject it anyway).
      const double big = ws.dqc.cwiseAbs().maxCoeff();
      if (big > 1) ws.dqc *= 1 / big;
      if (big < 1e-15) break;  // nothing moves: stalled
      ws.dq.setZero();
      for (int c = 0; c < na_; ++c) ws.dq[ws.active[c]] = ws.dqc[c];
      integrate(model_, q, ws.dq, ws.q_trial);
      project_to_limits(model_, ws.q_trial);
      forward_kinematics(model_, ws.q_trial, ws);
      std::swap(ws.e, ws.e_trial);
      const double cost_trial = effector_residuals(problem_, ws, errors);
      if (cost_trial < cost || (use_pull && cost_trial <= cost * (1 + 1e-9) + 1e-300)) {
        const double gain = cost > 0 ? (cost - cost_trial) / cost : 0;
        q = ws.q_trial;
        cost = cost_trial;
        lambda = std::max(lambda * 0.1, o_.min_damping);
        need_jacobian = true;
        best.offer(q, cost);
        if (detail::converged(problem_, o_, errors)) return true;
        if (o_.max_restarts > result_.restarts) {
          slow = gain < kSlowGain ? slow + 1 : 0;
          if (slow >= kSlowSteps) break;                                          // crawling into a local minimum
          if (it + 1 == kCheckIteration && cost > kCheckFraction * cost0) break;  // too slow a start
        }
      } else {
        std::swap(ws.e, ws.e_trial);  // keep the residual at q
        use_pull = false;             // retry without the null-space term first
        lambda *= 10;
        if (lambda > o_.max_damping) break;
      }
      if (budget.expired()) break;
    }
    return false;
  }

 private:
  auto residual() {
    if constexpr (M == Eigen::Dynamic)
      return ws_.e.head(m_);
    else
      return ws_.e.template head<M>();
  }

  /// The weighted Jacobian of every effector's residual rows over the active columns, in one
  /// pass up each effector's path (after forward_kinematics).
  void jacobian() {
    const Workspace& ws = ws_;
    J_.setZero();
    for (size_t i = 0; i < problem_.effectors.size(); ++i) {
      const Effector& ef = problem_.effectors[i];
      const int r = ws.effector_rows[i];
      const double wp = std::sqrt(ef.position_weight), wo = std::sqrt(ef.orientation_weight);
      const Eigen::Vector3d x = effector_position(ws, ef);
      for (int j = ef.joint; j >= 0; j = model_.joints[j].parent) {
        const Joint& jt = model_.joints[j];
        for (int v = jt.iv; v < jt.iv + jt.nv; ++v) {
          const int c = ws.dof_col[v];
          if (c < 0) continue;
          Eigen::Vector3d a, o;
          bool rot = true;
          if (jt.type == JointType::Hinge && jt.axis_index >= 0) {
            a = jt.axis_sign * ws.R[j].col(jt.axis_index);
            o = ws.p[j];
          } else {
            dof_axis(model_, ws, v, a, o, rot);
          }
          int row = r;
          if (ef.use_position) {
            J_.col(c).template segment<3>(row) = wp * (rot ? Eigen::Vector3d(a.cross(x - o)) : a);
            row += 3;
          }
          if (ef.use_orientation && rot) J_.col(c).template segment<3>(row) = wo * a;
        }
      }
    }
  }

  /// Freezes (and zeroes the column of) every coordinate at a bound that ws.dqc pushes out.
  bool freeze_outward(const Eigen::Ref<const Eigen::VectorXd>& q) {
    bool more = false;
    for (int c = 0; c < na_; ++c)
      if (!ws_.frozen[c] && detail::pushes_out(model_, q, ws_.active[c], ws_.dqc[c])) {
        ws_.frozen[c] = 1;
        J_.col(c).setZero();
        more = true;
      }
    return more;
  }

  /// One damped step into ws.dqc with the smaller normal system (frozen columns are zero):
  /// rows ≤ columns: (JJᵀ + λI) y = e, dq = Jᵀy;  else (JᵀJ + λI) dq = Jᵀe.
  void damped_step(double lambda) {
    Workspace& ws = ws_;
    if constexpr (M != Eigen::Dynamic) {
      if (rows_form_) {
        // JJᵀ (lower triangle) as a sum of rank-1 updates, one per column: contiguous,
        // fixed-size, unrolled.
        double A[M][M] = {};
        for (int c = 0; c < na_; ++c) {
          if (ws.frozen[c]) continue;
          const double* col = ws.Jc.data() + c * M;
          for (int i = 0; i < M; ++i)
            for (int k = 0; k <= i; ++k) A[i][k] += col[i] * col[k];
        }
        for (int i = 0; i < M; ++i) A[i][i] += lambda;
        if (!llt_fixed_.compute(A)) {  // not positive definite (λ underflowed): a failed step
          ws.dqc.setConstant(std::numeric_limits<double>::quiet_NaN());
          return;
        }
        const RowVec y = llt_fixed_.solve(residual());
        ws.dqc.noalias() = J_.transpose() * y;
        return;
      }
    }
    if (rows_form_) {
      auto A = ws.A.topLeftCorner(m_, m_);
      A.noalias() = J_ * J_.transpose();
      A.diagonal().array() += lambda;
      ws.llt.compute(A);
      ws.b.head(m_) = ws.llt.solve(residual());
      ws.dqc.noalias() = J_.transpose() * ws.b.head(m_);
    } else {
      auto A = ws.A.topLeftCorner(na_, na_);
      A.noalias() = J_.transpose() * J_;
      A.diagonal().array() += lambda;
      ws.llt.compute(A);
      ws.b.head(na_).noalias() = J_.transpose() * residual();
      ws.dqc = ws.llt.solve(ws.b.head(na_));
    }
  }

  /// Adds the null-space part of the pull: gc − J⁺_λ J gc (with the factor damped_step left).
  void add_null_space() {
    Workspace& ws = ws_;
    if constexpr (M != Eigen::Dynamic) {
      if (rows_form_) {
        const RowVec y = llt_fixed_.solve(J_ * ws.gc);
        ws.dqc += ws.gc;
        ws.dqc.noalias() -= J_.transpose() * y;
        return;
      }
    }
    if (rows_form_) {
      ws.b.head(m_).noalias() = J_ * ws.gc;
      ws.b.head(m_) = ws.llt.solve(ws.b.head(m_));
      ws.dqc += ws.gc;
      ws.dqc.noalias() -= J_.transpose() * ws.b.head(m_);
    } else {
      ws.Jdq.noalias() = J_ * ws.gc;
      ws.b.head(na_).noalias() = J_.transpose() * ws.Jdq;
      ws.dqc += ws.gc - ws.llt.solve(ws.b.head(na_));
    }
  }

  const Model& model_;
  const Problem& problem_;
  const SolveOptions& o_;
  Workspace& ws_;
  Result& result_;
  const int m_, na_;
  JMap J_;
  const bool rows_form_;
  SmallCholesky<M == Eigen::Dynamic ? 1 : M> llt_fixed_;
};

template <int M>
void run_lm(const Model& model, const Problem& problem, const SolveOptions& o, Workspace& ws,
            Eigen::Ref<Eigen::VectorXd> q, Result& result) {
  Lm<M> lm(model, problem, o, ws, result);
  detail::run_attempts(model, problem, o, ws, q, result,
                       [&](Eigen::Ref<Eigen::VectorXd> qa, const detail::Budget& budget, detail::Best& best) {
                         return lm.attempt(qa, budget, best);
                       });
}

}  // namespace

void solve_dls(const Model& model, const Problem& problem, const SolveOptions& o, Workspace& ws,
               Eigen::Ref<Eigen::VectorXd> q, Result& result) {
  detail::begin(model, problem, ws, q, result);
  collect_active(model, problem, ws);
  switch (ws.rows) {
    case 3: return run_lm<3>(model, problem, o, ws, q, result);
    case 6: return run_lm<6>(model, problem, o, ws, q, result);
    default: return run_lm<Eigen::Dynamic>(model, problem, o, ws, q, result);
  }
}

}  // namespace animkit::ik
