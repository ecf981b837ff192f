#include "animkit/ik/kinematics.h"
#include "animkit/ik/kinematics_internal.h"

#include <cmath>

#include "animkit/ik/limits.h"

namespace animkit::ik {

namespace {

/// Rotation about a unit axis (Rodrigues), cheaper than going through AngleAxis.
inline Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& a, double angle) {
  double s, c;
  sincos_fast(angle, s, c);
  const double t = 1 - c;
  Eigen::Matrix3d R;
  R << t * a.x() * a.x() + c, t * a.x() * a.y() - s * a.z(), t * a.x() * a.z() + s * a.y(),
      t * a.x() * a.y() + s * a.z(), t * a.y() * a.y() + c, t * a.y() * a.z() - s * a.x(),
      t * a.x() * a.z() - s * a.y(), t * a.y() * a.z() + s * a.x(), t * a.z() * a.z() + c;
  return R;
}

inline Eigen::Quaterniond quat_at(const Eigen::Ref<const Eigen::VectorXd>& q, int o) {
  return Eigen::Quaterniond(q[o + 3], q[o], q[o + 1], q[o + 2]);
}

inline Eigen::Quaterniond exp_quat(const Eigen::Vector3d& w) {
  const double th = w.norm();
  if (th < 1e-8) return Eigen::Quaterniond(1, w.x() / 2, w.y() / 2, w.z() / 2).normalized();
  const double s = std::sin(th / 2) / th;
  return Eigen::Quaterniond(std::cos(th / 2), w.x() * s, w.y() * s, w.z() * s);
}

inline Eigen::Vector3d log_quat(Eigen::Quaterniond q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double n = q.vec().norm();
  if (n < 1e-12) return 2 * q.vec();
  return (2 * std::atan2(n, q.w()) / n) * q.vec();
}

}  // namespace

void Workspace::prepare(const Model& model, const Problem& problem) {
  const size_t nj = model.joints.size();
  if (R.size() != nj) {
    R.resize(nj);
    p.resize(nj);
  }
  rows = 0;
  effector_rows.resize(problem.effectors.size());
  for (size_t i = 0; i < problem.effectors.size(); ++i) {
    effector_rows[i] = rows;
    rows += 3 * (problem.effectors[i].use_position + problem.effectors[i].use_orientation);
  }
  const int nv = model.nv;
  if (J.rows() != rows || J.cols() != nv) J.resize(rows, nv);
  if (e.size() != rows) e.resize(rows);
  if (e_trial.size() != rows) e_trial.resize(rows);
  const int na = std::min(rows, nv);
  if (A.rows() != na) A.resize(na, na);
  for (Eigen::VectorXd* v : {&g, &dq, &dq_free, &scale}) {
    if (v->size() != nv) v->resize(nv);
  }
  if (b.size() != std::max(rows, nv)) b.resize(std::max(rows, nv));
  for (Eigen::VectorXd* v : {&q_trial, &q_best, &q_start})
    if (v->size() != model.nq) v->resize(model.nq);
  if (llt.matrixLLT().rows() != na) llt = Eigen::LLT<Eigen::MatrixXd>(na);
  locked.assign(nv, 0);
  frozen.assign(nv, 0);
}

void forward_kinematics(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q, Workspace& ws) {
  const int n = model.size();
  if (static_cast<int>(ws.R.size()) != n) {  // a fresh workspace: size it (once)
    ws.R.resize(n);
    ws.p.resize(n);
  }
  // The frame of the previous joint as three columns and a position: a serial chain (parent =
  // previous joint, the common case) keeps it in registers instead of reloading what it just
  // stored, and columns written whole avoid store-to-load forwarding stalls.
  Eigen::Vector3d c0, c1, c2, pc;
  for (int j = 0; j < n; ++j) {
    const Joint& jt = model.joints[j];
    // The joint's rotation relative to its parent, L = origin · motion (columns l0, l1, l2),
    // and its offset t in the parent's frame: neither depends on the parent, so they overlap
    // with the parent's products.
    Eigen::Vector3d l0, l1, l2, t = jt.origin_translation;
    const Eigen::Matrix3d& O = jt.origin_matrix;
    if (jt.type == JointType::Hinge && jt.axis_index >= 0) {
      // About ±e_k: column k stays, the other two turn in their plane.
      double s, c;
      sincos_fast(q[jt.iq], s, c);
      s *= jt.axis_sign;
      const Eigen::Vector3d ok = O.col(jt.axis_index), oa = O.col((jt.axis_index + 1) % 3),
                            ob = O.col((jt.axis_index + 2) % 3);
      const Eigen::Vector3d la = c * oa + s * ob, lb = c * ob - s * oa;
      switch (jt.axis_index) {
        case 0: l0 = ok, l1 = la, l2 = lb; break;
        case 1: l1 = ok, l2 = la, l0 = lb; break;
        default: l2 = ok, l0 = la, l1 = lb; break;
      }
    } else {
      Eigen::Matrix3d L;
      switch (jt.type) {
        case JointType::Fixed: L = O; break;
        case JointType::Hinge: L.noalias() = O * axis_rotation(jt.axis, q[jt.iq]); break;
        case JointType::Slide:
          L = O;
          t.noalias() += O * (jt.axis * q[jt.iq]);
          break;
        case JointType::Ball: L.noalias() = O * quat_at(q, jt.iq).normalized().toRotationMatrix(); break;
        case JointType::Free:
          t.noalias() += O * q.segment<3>(jt.iq);
          L.noalias() = O * quat_at(q, jt.iq + 3).normalized().toRotationMatrix();
          break;
      }
      l0 = L.col(0);
      l1 = L.col(1);
      l2 = L.col(2);
    }
    if (jt.parent < 0) {
      c0 = l0, c1 = l1, c2 = l2, pc = t;
    } else {
      Eigen::Vector3d p0, p1, p2, pp;
      if (jt.parent == j - 1) {
        p0 = c0, p1 = c1, p2 = c2, pp = pc;
      } else {
        p0 = ws.R[jt.parent].col(0), p1 = ws.R[jt.parent].col(1), p2 = ws.R[jt.parent].col(2), pp = ws.p[jt.parent];
      }
      pc = pp + p0 * t[0] + p1 * t[1] + p2 * t[2];
      c0 = p0 * l0[0] + p1 * l0[1] + p2 * l0[2];
      c1 = p0 * l1[0] + p1 * l1[1] + p2 * l1[2];
      c2 = p0 * l2[0] + p1 * l2[1] + p2 * l2[2];
    }
    ws.R[j].col(0) = c0;
    ws.R[j].col(1) = c1;
    ws.R[j].col(2) = c2;
    ws.p[j] = pc;
  }
}

void dof_axis(const Model& model, const Workspace& ws, int v, Eigen::Vector3d& axis, Eigen::Vector3d& origin,
              bool& rotational) {
  const int j = model.dof_joint[v];
  const Joint& jt = model.joints[j];
  const int k = v - jt.iv;
  origin = ws.p[j];
  switch (jt.type) {
    case JointType::Hinge:
      axis = ws.R[j] * jt.axis;
      rotational = true;
      return;
    case JointType::Slide:
      axis = ws.R[j] * jt.axis;
      rotational = false;
      return;
    case JointType::Ball:
      axis = ws.R[j].col(k);
      rotational = true;
      return;
    case JointType::Free:
      if (k < 3) {
        // Translation is expressed in the placement frame (before the joint's own rotation).
        const Eigen::Matrix3d Rpl =
            jt.parent < 0 ? jt.origin_matrix : Eigen::Matrix3d(ws.R[jt.parent] * jt.origin_matrix);
        axis = Rpl.col(k);
        rotational = false;
      } else {
        axis = ws.R[j].col(k - 3);
        rotational = true;
      }
      return;
    case JointType::Fixed: break;
  }
  axis.setZero();
  rotational = true;
}

void point_jacobian(const Model& model, const Workspace& ws, int joint, const Eigen::Vector3d& x,
                    Eigen::Ref<Eigen::MatrixXd> J) {
  J.setZero();
  for (int j = joint; j >= 0; j = model.joints[j].parent) {
    const Joint& jt = model.joints[j];
    for (int v = jt.iv; v < jt.iv + jt.nv; ++v) {
      Eigen::Vector3d a, o;
      bool rot;
      dof_axis(model, ws, v, a, o, rot);
      if (rot) {
        J.col(v).head<3>() = a.cross(x - o);
        J.col(v).tail<3>() = a;
      } else {
        J.col(v).head<3>() = a;
      }
    }
  }
}

void integrate(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q,
               const Eigen::Ref<const Eigen::VectorXd>& dq, Eigen::Ref<Eigen::VectorXd> out) {
  for (const Joint& jt : model.joints) {
    switch (jt.type) {
      case JointType::Fixed: break;
      case JointType::Hinge:
      case JointType::Slide: out[jt.iq] = q[jt.iq] + dq[jt.iv]; break;
      case JointType::Free: out.segment<3>(jt.iq) = q.segment<3>(jt.iq) + dq.segment<3>(jt.iv); [[fallthrough]];
      case JointType::Ball: {
        const int oq = jt.iq + (jt.type == JointType::Free ? 3 : 0), ov = jt.iv + (jt.type == JointType::Free ? 3 : 0);
        const Eigen::Quaterniond r = (quat_at(q, oq) * exp_quat(dq.segment<3>(ov))).normalized();
        out.segment<4>(oq) = r.coeffs();
        break;
      }
    }
  }
}

void difference(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q0,
                const Eigen::Ref<const Eigen::VectorXd>& q1, Eigen::Ref<Eigen::VectorXd> out) {
  for (const Joint& jt : model.joints) {
    switch (jt.type) {
      case JointType::Fixed: break;
      case JointType::Hinge:
      case JointType::Slide: out[jt.iv] = q1[jt.iq] - q0[jt.iq]; break;
      case JointType::Free: out.segment<3>(jt.iv) = q1.segment<3>(jt.iq) - q0.segment<3>(jt.iq); [[fallthrough]];
      case JointType::Ball: {
        const int oq = jt.iq + (jt.type == JointType::Free ? 3 : 0), ov = jt.iv + (jt.type == JointType::Free ? 3 : 0);
        out.segment<3>(ov) = log_quat(quat_at(q0, oq).normalized().conjugate() * quat_at(q1, oq).normalized());
        break;
      }
    }
  }
}

void random_configuration(const Model& model, Random& rng, const Eigen::Ref<const Eigen::VectorXd>& q_keep,
                          const std::vector<unsigned char>& locked_dofs, Eigen::Ref<Eigen::VectorXd> out) {
  out = q_keep;
  for (const Joint& jt : model.joints) {
    if (jt.nv == 0 || locked_dofs[jt.iv]) continue;
    switch (jt.type) {
      case JointType::Fixed: break;
      case JointType::Hinge: {
        const double lo = std::isfinite(jt.lower) ? jt.lower : -M_PI, hi = std::isfinite(jt.upper) ? jt.upper : M_PI;
        out[jt.iq] = rng.uniform(std::max(lo, std::min(hi, lo)), std::max(lo, hi));
        break;
      }
      case JointType::Slide:
        if (std::isfinite(jt.lower) && std::isfinite(jt.upper)) out[jt.iq] = rng.uniform(jt.lower, jt.upper);
        break;
      case JointType::Ball:
      case JointType::Free: {
        // Uniform rotation (Shoemake), then onto the limits.
        const double u1 = rng.uniform(), u2 = 2 * M_PI * rng.uniform(), u3 = 2 * M_PI * rng.uniform();
        const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
        const Eigen::Quaterniond r(a * std::cos(u2), a * std::sin(u2), b * std::sin(u3), b * std::cos(u3));
        const int oq = jt.iq + (jt.type == JointType::Free ? 3 : 0);
        out.segment<4>(oq) = project_ball(r, jt.ball).coeffs();
        break;
      }
    }
  }
}

Eigen::Vector3d log_rotation(const Eigen::Matrix3d& R) {
  // Via the quaternion: stable for every angle including π.
  return log_quat(Eigen::Quaterniond(R));
}

double effector_residuals(const Problem& problem, Workspace& ws, std::vector<EffectorError>& errors) {
  double cost = 0;
  int r = 0;
  for (size_t i = 0; i < problem.effectors.size(); ++i) {
    const Effector& ef = problem.effectors[i];
    EffectorError& err = errors[i];
    err = {};
    if (ef.use_position) {
      const Eigen::Vector3d d = ef.target_position - effector_position(ws, ef);
      err.position = d.norm();
      ws.e.segment<3>(r) = std::sqrt(ef.position_weight) * d;
      r += 3;
    }
    if (ef.use_orientation) {
      const Eigen::Vector3d w = log_rotation(ef.target_orientation.toRotationMatrix() * ws.R[ef.joint].transpose());
      err.orientation = w.norm();
      ws.e.segment<3>(r) = std::sqrt(ef.orientation_weight) * w;
      r += 3;
    }
  }
  cost = 0.5 * ws.e.head(r).squaredNorm();
  return cost;
}

}  // namespace animkit::ik
