#include "animkit/ik/limits.h"

#include <algorithm>
#include <cmath>

#include "animkit/core/euler.h"

namespace animkit::ik {

namespace {

double wrap_pi(double a) {
  a = std::remainder(a, 2 * M_PI);
  return a;
}

double angular_distance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return 2 * std::acos(std::min(1.0, std::abs(a.dot(b))));
}

}  // namespace

void swing_twist(const Eigen::Quaterniond& q, const Eigen::Vector3d& axis, Eigen::Quaterniond& swing,
                 Eigen::Quaterniond& twist) {
  const double p = q.vec().dot(axis);
  const double n = std::sqrt(p * p + q.w() * q.w());
  if (n < 1e-12) {
    twist = Eigen::Quaterniond::Identity();  // half-turn swing: any twist works, take none
  } else {
    twist = Eigen::Quaterniond(q.w() / n, axis.x() * p / n, axis.y() * p / n, axis.z() * p / n);
  }
  swing = q * twist.conjugate();
}

void swing_twist_angles(const Eigen::Quaterniond& q, const Eigen::Vector3d& axis, double& swing_angle,
                        double& twist_angle) {
  Eigen::Quaterniond s, t;
  swing_twist(q, axis, s, t);
  // twist = (cos φ/2, sin φ/2 · axis); sign of (w, p) is the double cover, fold to (−π, π].
  twist_angle = wrap_pi(2 * std::atan2(t.vec().dot(axis), t.w()));
  swing_angle = 2 * std::atan2(s.vec().norm(), std::abs(s.w()));
}

Eigen::Quaterniond project_ball(const Eigen::Quaterniond& q_in, const BallLimits& lim) {
  const Eigen::Quaterniond q = q_in.normalized();
  switch (lim.kind) {
    case BallLimits::Kind::None: return q;
    case BallLimits::Kind::SwingTwist: {
      Eigen::Quaterniond s, t;
      swing_twist(q, lim.twist_axis, s, t);
      if (s.w() < 0) s.coeffs() = -s.coeffs();
      if (t.w() < 0) t.coeffs() = -t.coeffs();
      double tw = wrap_pi(2 * std::atan2(t.vec().dot(lim.twist_axis), t.w()));
      tw = std::clamp(tw, lim.twist_min, lim.twist_max);
      const double sn = s.vec().norm();
      double sw = 2 * std::atan2(sn, s.w());
      Eigen::Quaterniond s2 = s;
      if (sw > lim.swing_max) {
        sw = lim.swing_max;
        const Eigen::Vector3d ax = sn > 1e-15 ? Eigen::Vector3d(s.vec() / sn) : Eigen::Vector3d::UnitX();
        s2 = Eigen::Quaterniond(Eigen::AngleAxisd(sw, ax));
      }
      return (s2 * Eigen::Quaterniond(Eigen::AngleAxisd(tw, lim.twist_axis))).normalized();
    }
    case BallLimits::Kind::Euler: {
      const Eigen::Vector3d a = euler_from_quaternion(q, lim.euler_axes);
      const Eigen::Vector3d b = other_euler_solution(a, lim.euler_axes);
      const Eigen::Vector3d ca = a.cwiseMax(lim.euler_min).cwiseMin(lim.euler_max);
      const Eigen::Vector3d cb = b.cwiseMax(lim.euler_min).cwiseMin(lim.euler_max);
      const Eigen::Quaterniond qa = quaternion_from_euler(ca, lim.euler_axes),
                               qb = quaternion_from_euler(cb, lim.euler_axes);
      return angular_distance(qa, q) <= angular_distance(qb, q) ? qa : qb;
    }
  }
  return q;
}

bool ball_within_limits(const Eigen::Quaterniond& q, const BallLimits& lim, double tol) {
  switch (lim.kind) {
    case BallLimits::Kind::None: return true;
    case BallLimits::Kind::SwingTwist: {
      double sw, tw;
      swing_twist_angles(q.normalized(), lim.twist_axis, sw, tw);
      return sw <= lim.swing_max + tol && tw >= lim.twist_min - tol && tw <= lim.twist_max + tol;
    }
    case BallLimits::Kind::Euler: {
      const Eigen::Vector3d a = euler_from_quaternion(q, lim.euler_axes);
      const Eigen::Vector3d b = other_euler_solution(a, lim.euler_axes);
      auto inside = [&](const Eigen::Vector3d& x) {
        return (x.array() >= lim.euler_min.array() - tol).all() && (x.array() <= lim.euler_max.array() + tol).all();
      };
      return inside(a) || inside(b);
    }
  }
  return true;
}

void project_to_limits(const Model& model, Eigen::Ref<Eigen::VectorXd> q) {
  for (const Joint& j : model.joints) {
    switch (j.type) {
      case JointType::Fixed: break;
      case JointType::Hinge:
      case JointType::Slide: q[j.iq] = std::clamp(q[j.iq], j.lower, j.upper); break;
      case JointType::Free:
        for (int k = 0; k < 3; ++k)
          q[j.iq + k] = std::clamp(q[j.iq + k], j.translation_lower[k], j.translation_upper[k]);
        [[fallthrough]];
      case JointType::Ball: {
        const int o = j.iq + (j.type == JointType::Free ? 3 : 0);
        Eigen::Map<Eigen::Quaterniond> r(q.data() + o);
        r = project_ball(r, j.ball);
        break;
      }
    }
  }
}

bool within_limits(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q, double tol, int* joint) {
  if (joint) *joint = -1;
  for (int ji = 0; ji < model.size(); ++ji) {
    const Joint& j = model.joints[ji];
    bool ok = true;
    switch (j.type) {
      case JointType::Fixed: break;
      case JointType::Hinge:
      case JointType::Slide: ok = q[j.iq] >= j.lower - tol && q[j.iq] <= j.upper + tol; break;
      case JointType::Free:
        for (int k = 0; k < 3; ++k)
          ok = ok && q[j.iq + k] >= j.translation_lower[k] - tol && q[j.iq + k] <= j.translation_upper[k] + tol;
        [[fallthrough]];
      case JointType::Ball: {
        const int o = j.iq + (j.type == JointType::Free ? 3 : 0);
        ok = ok && ball_within_limits(Eigen::Quaterniond(q[o + 3], q[o], q[o + 1], q[o + 2]), j.ball, tol);
        break;
      }
    }
    if (!ok) {
      if (joint) *joint = ji;
      return false;
    }
  }
  return true;
}

}  // namespace animkit::ik
