#include "animkit/ik/model.h"

#include <algorithm>
#include <cmath>

#include "animkit/core/error.h"

namespace animkit::ik {

const char* to_string(JointType t) {
  switch (t) {
    case JointType::Fixed: return "fixed";
    case JointType::Hinge: return "hinge";
    case JointType::Slide: return "slide";
    case JointType::Ball: return "ball";
    case JointType::Free: return "free";
  }
  return "?";
}

int joint_nq(JointType t) {
  switch (t) {
    case JointType::Fixed: return 0;
    case JointType::Hinge:
    case JointType::Slide: return 1;
    case JointType::Ball: return 4;
    case JointType::Free: return 7;
  }
  return 0;
}

int joint_nv(JointType t) {
  switch (t) {
    case JointType::Fixed: return 0;
    case JointType::Hinge:
    case JointType::Slide: return 1;
    case JointType::Ball: return 3;
    case JointType::Free: return 6;
  }
  return 0;
}

int Model::find(std::string_view name) const {
  for (int j = 0; j < size(); ++j)
    if (joints[j].name == name) return j;
  return -1;
}

int Model::add_joint(Joint j) {
  joints.push_back(std::move(j));
  return size() - 1;
}

bool Model::is_ancestor(int ancestor, int j) const {
  for (; j >= 0; j = joints[j].parent)
    if (j == ancestor) return true;
  return false;
}

void Model::finalize() {
  nq = nv = 0;
  dof_joint.clear();
  dof_qindex.clear();
  for (int j = 0; j < size(); ++j) {
    Joint& jt = joints[j];
    const std::string where = "joint " + std::to_string(j) + " (" + jt.name + ")";
    if (jt.parent < -1 || jt.parent >= j)
      throw InputError("", where, "parent " + std::to_string(jt.parent) + " does not precede it");
    if (!jt.origin_translation.allFinite() || !jt.origin_rotation.coeffs().allFinite() ||
        std::abs(jt.origin_rotation.norm() - 1) > 1e-6)
      throw InputError("", where, "placement must be finite with a unit quaternion");
    jt.origin_rotation.normalize();
    jt.origin_matrix = jt.origin_rotation.toRotationMatrix();
    if (jt.type == JointType::Hinge || jt.type == JointType::Slide) {
      if (!jt.axis.allFinite() || !(jt.axis.norm() > 1e-12))
        throw InputError("", where, "axis must be a non-zero vector");
      jt.axis.normalize();
      jt.axis_index = -1;
      jt.axis_sign = 1;
      for (int k = 0; k < 3; ++k)
        if (std::abs(jt.axis[k]) == 1 && jt.axis[(k + 1) % 3] == 0 && jt.axis[(k + 2) % 3] == 0) {
          jt.axis_index = k;
          jt.axis_sign = jt.axis[k];
        }
      if (std::isnan(jt.lower) || std::isnan(jt.upper) || jt.lower > jt.upper)
        throw InputError(
            "", where, "lower limit " + std::to_string(jt.lower) + " exceeds upper limit " + std::to_string(jt.upper));
    }
    if (jt.type == JointType::Ball || jt.type == JointType::Free) {
      const BallLimits& b = jt.ball;
      if (b.kind == BallLimits::Kind::SwingTwist) {
        if (!b.twist_axis.allFinite() || !(b.twist_axis.norm() > 1e-12))
          throw InputError("", where, "twist axis must be a non-zero vector");
        jt.ball.twist_axis.normalize();
        if (!(b.swing_max >= 0) || !(b.twist_min <= b.twist_max))
          throw InputError("", where, "swing limit must be ≥ 0 and twist_min ≤ twist_max");
      }
      if (b.kind == BallLimits::Kind::Euler) {
        for (int k = 0; k < 3; ++k) {
          if (b.euler_axes[k] < 0 || b.euler_axes[k] > 2)
            throw InputError("", where, "Euler axes must be 0 (X), 1 (Y) or 2 (Z)");
          if (!(b.euler_min[k] <= b.euler_max[k])) throw InputError("", where, "Euler lower limit exceeds upper limit");
        }
        if (b.euler_axes[0] == b.euler_axes[1] || b.euler_axes[1] == b.euler_axes[2])
          throw InputError("", where, "Euler order repeats an axis in succession");
      }
    }
    if (jt.type == JointType::Free)
      for (int k = 0; k < 3; ++k)
        if (!(jt.translation_lower[k] <= jt.translation_upper[k]))
          throw InputError("", where, "translation lower limit exceeds upper limit");
    jt.nq = joint_nq(jt.type);
    jt.nv = joint_nv(jt.type);
    jt.iq = nq;
    jt.iv = nv;
    nq += jt.nq;
    nv += jt.nv;
    for (int k = 0; k < jt.nv; ++k) {
      dof_joint.push_back(j);
      const bool box =
          jt.type == JointType::Hinge || jt.type == JointType::Slide || (jt.type == JointType::Free && k < 3);
      dof_qindex.push_back(box ? jt.iq + k : -1);
    }
  }
  neutral = Eigen::VectorXd::Zero(nq);
  dof_lower = Eigen::VectorXd::Constant(nv, -std::numeric_limits<double>::infinity());
  dof_upper = Eigen::VectorXd::Constant(nv, std::numeric_limits<double>::infinity());
  for (const Joint& jt : joints) {
    if (jt.type == JointType::Ball) neutral[jt.iq + 3] = 1;
    if (jt.type == JointType::Free) neutral[jt.iq + 6] = 1;
    if (jt.type == JointType::Hinge || jt.type == JointType::Slide) {
      dof_lower[jt.iv] = jt.lower;
      dof_upper[jt.iv] = jt.upper;
      // The neutral configuration must respect the limits: take the value nearest to 0.
      neutral[jt.iq] = std::clamp(0.0, jt.lower, jt.upper);
    }
    if (jt.type == JointType::Free) {
      dof_lower.segment<3>(jt.iv) = jt.translation_lower;
      dof_upper.segment<3>(jt.iv) = jt.translation_upper;
      for (int k = 0; k < 3; ++k)
        neutral[jt.iq + k] = std::clamp(0.0, jt.translation_lower[k], jt.translation_upper[k]);
    }
  }
}

Eigen::Quaterniond quaternion_from_rpy(double roll, double pitch, double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

Model model_from_chain(const ChainDescription& chain) {
  Model m;
  int parent = -1;
  for (const ChainJoint& cj : chain.joints) {
    Joint j;
    j.name = cj.name;
    j.parent = parent;
    j.type = cj.prismatic ? JointType::Slide : JointType::Hinge;
    j.origin_translation = cj.origin_xyz;
    j.origin_rotation = cj.origin_rotation;
    j.axis = cj.axis;
    j.lower = cj.lower;
    j.upper = cj.upper;
    parent = m.add_joint(std::move(j));
  }
  Joint tip;
  tip.name = "tip";
  tip.parent = parent;
  tip.type = JointType::Fixed;
  tip.origin_translation = chain.tip_xyz;
  tip.origin_rotation = chain.tip_rotation;
  m.add_joint(std::move(tip));
  m.finalize();
  return m;
}

}  // namespace animkit::ik
