// Analytic two-bone IK (arm, leg): law of cosines for the middle joint, then the root aims the
// end at the target and turns the bend plane towards the pole.
#include <algorithm>
#include <cmath>

#include "animkit/core/error.h"
#include "animkit/ik/detail.h"
#include "animkit/ik/limits.h"

namespace animkit::ik {

namespace {

int movable_ancestor(const Model& model, const Workspace& ws, int j) {
  for (j = model.joints[j].parent; j >= 0; j = model.joints[j].parent)
    if (model.joints[j].nv > 0 && !ws.locked[model.joints[j].iv]) return j;
  return -1;
}

/// Unit vector ⟂ to v (any), for degenerate planes.
Eigen::Vector3d perpendicular(const Eigen::Vector3d& v) {
  const Eigen::Vector3d a = std::abs(v.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return v.cross(a).normalized();
}

/// Rotation taking direction a to direction b (minimal), as a matrix.
Eigen::Matrix3d align(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
}

}  // namespace

void solve_two_bone(const Model& model, const Problem& problem, const SolveOptions& o, Workspace& ws,
                    Eigen::Ref<Eigen::VectorXd> q, Result& result) {
  detail::begin(model, problem, ws, q, result);
  for (size_t i = 0; i < problem.effectors.size(); ++i) {
    const Effector& e = problem.effectors[i];
    forward_kinematics(model, q, ws);
    const std::string where = "effectors[" + std::to_string(i) + "] (" + model.joints[e.joint].name + ")";
    if (e.use_position) {
      // The end point is the effector; the middle joint the nearest movable joint above its
      // point (the effector's own joint when the point is offset from it), the root the next.
      const Joint& ej = model.joints[e.joint];
      const bool own = e.point.norm() > 1e-12 && ej.nv > 0 && !ws.locked[ej.iv];
      const int mid = own ? e.joint : movable_ancestor(model, ws, e.joint);
      const int root = mid >= 0 ? movable_ancestor(model, ws, mid) : -1;
      if (mid < 0 || root < 0) throw InputError("", where, "two-bone IK needs two movable joints above the effector");
      const JointType rt = model.joints[root].type, mt = model.joints[mid].type;
      if (rt != JointType::Ball && rt != JointType::Free)
        throw InputError("", where, "two-bone IK needs a ball joint at the root (" + model.joints[root].name + ")");
      if (mt != JointType::Ball && mt != JointType::Free && mt != JointType::Hinge)
        throw InputError("", where, "two-bone IK needs a ball or hinge middle joint (" + model.joints[mid].name + ")");
      const Eigen::Vector3d A = ws.p[root], B = ws.p[mid], C = effector_position(ws, e), T = e.target_position;
      const double l1 = (B - A).norm(), l2 = (C - B).norm();
      // Branch-free reach clamp: the reachable distances are [|l1 − l2|, l1 + l2].
      const double d = std::clamp((T - A).norm(), std::abs(l1 - l2), l1 + l2);
      const double denom = std::max(2 * l1 * l2, 1e-300);
      const double cos_want = std::clamp((l1 * l1 + l2 * l2 - d * d) / denom, -1.0, 1.0);
      const double cos_now = std::clamp(2 * (A - B).dot(C - B) / denom, -1.0, 1.0);
      const double beta_want = std::acos(cos_want), beta_now = std::acos(cos_now);
      // Bend axis: the current plane's normal; straight (or zero-length) chains take the
      // pole's plane, else any perpendicular.
      Eigen::Vector3d n = (A - B).cross(C - B);
      if (n.norm() < 1e-9 * (l1 * l2 + 1e-300)) {
        const Eigen::Vector3d pole_dir = o.pole.isZero() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(o.pole - A);
        n = (T - A).cross(pole_dir);
        // The middle joint must bend towards the pole: n = (A − B) × (C − B) with B moved
        // towards the pole gives the pole-side sign below.
        // Only the part ⟂ to the lower bone bends it.
        const Eigen::Vector3d v =
            (C - B).norm() > 1e-12 ? Eigen::Vector3d((C - B).normalized()) : Eigen::Vector3d::UnitY();
        n -= n.dot(v) * v;
        n = n.norm() > 1e-12 ? Eigen::Vector3d(-n) : perpendicular(v);
      }
      n.normalize();
      if (mt == JointType::Hinge) {
        // The hinge fixes the bend axis; the sign of the turn follows it.
        const Joint& jt = model.joints[mid];
        const Eigen::Vector3d h = ws.R[mid] * jt.axis;
        const double s = std::copysign(1.0, h.dot(n) == 0 ? 1.0 : h.dot(n));
        q[jt.iq] = std::clamp(q[jt.iq] + s * (beta_want - beta_now), jt.lower, jt.upper);
      } else {
        detail::rotate_ball_joint(model, ws, mid, Eigen::AngleAxisd(beta_want - beta_now, n).toRotationMatrix(), q);
      }
      forward_kinematics(model, q, ws);
      // Root: aim A→C along A→T, then swing the bend plane about A→T towards the pole.
      const Eigen::Vector3d C1 = effector_position(ws, e);
      const Eigen::Vector3d to_t = (T - A).norm() > 1e-12 ? Eigen::Vector3d(T - A) : Eigen::Vector3d(C1 - A);
      Eigen::Matrix3d Q = (C1 - A).norm() > 1e-12 ? align(C1 - A, to_t) : Eigen::Matrix3d::Identity();
      if (!o.pole.isZero()) {
        const Eigen::Vector3d axis = to_t.normalized();
        Eigen::Vector3d b = Q * (ws.p[mid] - A), p = o.pole - A;
        b -= b.dot(axis) * axis;
        p -= p.dot(axis) * axis;
        if (b.norm() > 1e-12 && p.norm() > 1e-12)
          Q = Eigen::AngleAxisd(std::atan2(axis.dot(b.cross(p)), b.dot(p)), axis).toRotationMatrix() * Q;
      }
      detail::rotate_ball_joint(model, ws, root, Q, q);
    }
    if (e.use_orientation) {
      forward_kinematics(model, q, ws);
      const Joint& jt = model.joints[e.joint];
      if ((jt.type == JointType::Ball || jt.type == JointType::Free) && !ws.locked[jt.iv])
        detail::rotate_ball_joint(model, ws, e.joint,
                                  e.target_orientation.toRotationMatrix() * ws.R[e.joint].transpose(), q);
    }
  }
  result.iterations = 1;
  detail::finish(model, problem, o, ws, q, result);
}

}  // namespace animkit::ik
