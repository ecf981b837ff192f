// Cyclic coordinate descent: one joint at a time, each taking its closed-form best rotation.
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "animkit/ik/detail.h"
#include "animkit/ik/limits.h"

namespace animkit::ik {

namespace detail {

double best_hinge_angle(const Eigen::Vector3d& h, const Pair* pairs, int count) {
  double s = 0, c = 0;
  for (int k = 0; k < count; ++k) {
    const Pair& p = pairs[k];
    s += p.w * h.dot(p.a.cross(p.b));
    c += p.w * (p.a.dot(p.b) - p.a.dot(h) * p.b.dot(h));
  }
  return (s == 0 && c == 0) ? 0.0 : std::atan2(s, c);
}

Eigen::Matrix3d best_rotation(const Pair* pairs, int count) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  double scale = 0;
  for (int k = 0; k < count; ++k) {
    H.noalias() += pairs[k].w * pairs[k].a * pairs[k].b.transpose();
    scale += pairs[k].w * pairs[k].a.norm() * pairs[k].b.norm();
  }
  if (!(scale > 0)) return Eigen::Matrix3d::Identity();
  H.diagonal().array() += 1e-6 * scale;
  // max tr(Q H) over rotations: H = U S Vᵀ → Q = V diag(1, 1, det(V Uᵀ)) Uᵀ.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixV() * D * svd.matrixU().transpose();
}

void rotate_ball_joint(const Model& model, const Workspace& ws, int j, const Eigen::Matrix3d& Q,
                       Eigen::Ref<Eigen::VectorXd> q) {
  const Joint& jt = model.joints[j];
  const int o = jt.iq + (jt.type == JointType::Free ? 3 : 0);
  Eigen::Map<Eigen::Quaterniond> r(q.data() + o);
  const Eigen::Matrix3d delta = ws.R[j].transpose() * Q * ws.R[j];
  r = project_ball((r * Eigen::Quaterniond(delta)).normalized(), jt.ball);
}

}  // namespace detail

namespace {

/// Pairs (about pivot o) of every effector below joint j: its point → its target, and for
/// orientation targets the frame's axes → the target frame's axes.
int gather_pairs(const Model& model, const Problem& problem, const Workspace& ws, int j, const Eigen::Vector3d& o,
                 std::vector<detail::Pair>& pairs, bool positions_only = false) {
  pairs.clear();
  for (const Effector& e : problem.effectors) {
    if (!model.is_ancestor(j, e.joint)) continue;
    if (e.use_position && e.position_weight > 0)
      pairs.push_back({effector_position(ws, e) - o, e.target_position - o, e.position_weight});
    if (e.use_orientation && !positions_only && e.orientation_weight > 0) {
      const Eigen::Matrix3d Rt = e.target_orientation.toRotationMatrix();
      for (int k = 0; k < 3; ++k) pairs.push_back({ws.R[e.joint].col(k), Rt.col(k), e.orientation_weight / 2});
    }
  }
  return static_cast<int>(pairs.size());
}

}  // namespace

void solve_ccd(const Model& model, const Problem& problem, const SolveOptions& o, Workspace& ws,
               Eigen::Ref<Eigen::VectorXd> q, Result& result) {
  detail::begin(model, problem, ws, q, result);
  std::vector<EffectorError>& errors = result.errors;
  // Joints that move some effector, visited from the tips towards the root.
  ws.chain.clear();
  for (int j = model.size() - 1; j >= 0; --j) {
    const Joint& jt = model.joints[j];
    if (jt.nv == 0 || ws.locked[jt.iv]) continue;
    for (const Effector& e : problem.effectors)
      if (model.is_ancestor(j, e.joint)) {
        ws.chain.push_back(j);
        break;
      }
  }
  std::vector<detail::Pair> pairs;
  pairs.reserve(4 * problem.effectors.size());
  auto attempt = [&](Eigen::Ref<Eigen::VectorXd> q, const detail::Budget& budget, detail::Best& best) {
    forward_kinematics(model, q, ws);
    double cost = effector_residuals(problem, ws, errors);
    for (int it = 0; it <= o.max_iterations; ++it) {
      best.offer(q, cost);
      if (detail::converged(problem, o, errors)) return true;
      if (it == o.max_iterations || budget.expired()) break;
      ++result.iterations;
      for (int j : ws.chain) {
        const Joint& jt = model.joints[j];
        forward_kinematics(model, q, ws);
        const Eigen::Vector3d pivot = ws.p[j];
        if (jt.type == JointType::Hinge) {
          const int n = gather_pairs(model, problem, ws, j, pivot, pairs);
          q[jt.iq] =
              std::clamp(q[jt.iq] + detail::best_hinge_angle(ws.R[j] * jt.axis, pairs.data(), n), jt.lower, jt.upper);
        } else if (jt.type == JointType::Slide) {
          const Eigen::Vector3d h = ws.R[j] * jt.axis;
          double num = 0, den = 0;
          for (const Effector& e : problem.effectors)
            if (e.use_position && model.is_ancestor(j, e.joint)) {
              num += e.position_weight * h.dot(e.target_position - effector_position(ws, e));
              den += e.position_weight;
            }
          if (den > 0) q[jt.iq] = std::clamp(q[jt.iq] + num / den, jt.lower, jt.upper);
        } else {  // Ball, Free
          if (jt.type == JointType::Free) {
            Eigen::Vector3d d = Eigen::Vector3d::Zero();
            double den = 0;
            for (const Effector& e : problem.effectors)
              if (e.use_position && model.is_ancestor(j, e.joint)) {
                d += e.position_weight * (e.target_position - effector_position(ws, e));
                den += e.position_weight;
              }
            if (den > 0) {
              const Eigen::Matrix3d Rpl =
                  jt.parent < 0 ? jt.origin_matrix : Eigen::Matrix3d(ws.R[jt.parent] * jt.origin_matrix);
              q.segment<3>(jt.iq) += Rpl.transpose() * (d / den);
              for (int k = 0; k < 3; ++k)
                q[jt.iq + k] = std::clamp(q[jt.iq + k], jt.translation_lower[k], jt.translation_upper[k]);
              forward_kinematics(model, q, ws);
            }
          }
          const int n = gather_pairs(model, problem, ws, j, ws.p[j], pairs);
          detail::rotate_ball_joint(model, ws, j, detail::best_rotation(pairs.data(), n), q);
        }
      }
      forward_kinematics(model, q, ws);
      const double next = effector_residuals(problem, ws, errors);
      const bool slow = !(next < cost * (1 - 1e-9));
      cost = next;
      if (slow && !detail::converged(problem, o, errors)) {
        best.offer(q, cost);
        break;  // stalled: restart (if allowed)
      }
    }
    return false;
  };
  detail::run_attempts(model, problem, o, ws, q, result, attempt);
}

}  // namespace animkit::ik
