#include "animkit/ik/skeleton_ik.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "animkit/core/error.h"
#include "animkit/ik/kinematics.h"
#include "animkit/ik/limits.h"
#include "animkit/ik/solve.h"

namespace animkit::ik {

namespace {

/// Cumulative uniform scale above each joint (the parents' product), from the pose's scales.
std::vector<double> parent_scales(const Skeleton& sk, std::span<const Transform> pose) {
  std::vector<double> above(sk.size(), 1.0), at(sk.size(), 1.0);
  for (int j = 0; j < sk.size(); ++j) {
    const Vec3& s = pose[j].scale;
    const double uniform = (std::abs(s.x()) + std::abs(s.y()) + std::abs(s.z())) / 3.0;
    above[j] = sk.parents[j] < 0 ? 1.0 : at[sk.parents[j]];
    at[j] = above[j] * uniform;
  }
  return above;
}

}  // namespace

Model model_from_skeleton(const Skeleton& sk, std::span<const Transform> pose, const SkeletonModelOptions& options) {
  sk.validate();
  if (pose.empty()) pose = sk.rest;
  if (static_cast<int>(pose.size()) != sk.size())
    throw InputError(
        "", "pose",
        "has " + std::to_string(pose.size()) + " transforms, the skeleton " + std::to_string(sk.size()) + " joints");
  const std::vector<double> scale = parent_scales(sk, pose);
  std::vector<int> first_child(sk.size(), -1);
  for (int j = sk.size() - 1; j >= 0; --j)
    if (sk.parents[j] >= 0) first_child[sk.parents[j]] = j;
  Model m;
  for (int j = 0; j < sk.size(); ++j) {
    Joint jt;
    jt.name = sk.names[j];
    jt.parent = sk.parents[j];
    jt.type = (jt.parent < 0 && options.root_translates) ? JointType::Free : JointType::Ball;
    jt.origin_translation = scale[j] * pose[j].translation.cast<double>();
    jt.origin_rotation = sk.rest[j].rotation.cast<double>().normalized();
    if (!jt.origin_translation.allFinite() || !jt.origin_rotation.coeffs().allFinite())
      throw InputError("", "joint " + std::to_string(j) + " (" + jt.name + ")", "has a non-finite transform");
    const int c = first_child[j];
    const Eigen::Vector3d bone = c >= 0 ? Eigen::Vector3d(pose[c].translation.cast<double>()) : Eigen::Vector3d::Zero();
    jt.ball.twist_axis = bone.norm() > 1e-9 ? Eigen::Vector3d(bone.normalized()) : Eigen::Vector3d::UnitY();
    m.add_joint(std::move(jt));
  }
  m.finalize();
  return m;
}

void configuration_from_pose(const Model& m, const Skeleton& sk, std::span<const Transform> pose,
                             Eigen::Ref<Eigen::VectorXd> q) {
  if (m.size() != sk.size() || static_cast<int>(pose.size()) != sk.size() || q.size() != m.nq)
    throw InputError("", "pose", "model, skeleton, pose and configuration sizes differ");
  const std::vector<double> scale = parent_scales(sk, pose);
  for (int j = 0; j < m.size(); ++j) {
    const Joint& jt = m.joints[j];
    const Eigen::Quaterniond local = jt.origin_rotation.conjugate() * pose[j].rotation.cast<double>().normalized();
    switch (jt.type) {
      case JointType::Fixed: break;
      case JointType::Hinge: {
        double swing, twist;
        swing_twist_angles(local, jt.axis, swing, twist);
        q[jt.iq] = twist;
        break;
      }
      case JointType::Slide:
        q[jt.iq] = jt.axis.dot(scale[j] * pose[j].translation.cast<double>() - jt.origin_translation);
        break;
      case JointType::Free:
        q.segment<3>(jt.iq) =
            jt.origin_rotation.conjugate() * (scale[j] * pose[j].translation.cast<double>() - jt.origin_translation);
        q.segment<4>(jt.iq + 3) = local.coeffs();
        break;
      case JointType::Ball: q.segment<4>(jt.iq) = local.coeffs(); break;
    }
  }
}

void pose_from_configuration(const Model& m, const Skeleton& sk, const Eigen::Ref<const Eigen::VectorXd>& q,
                             std::span<Transform> pose) {
  if (m.size() != sk.size() || static_cast<int>(pose.size()) != sk.size() || q.size() != m.nq)
    throw InputError("", "pose", "model, skeleton, pose and configuration sizes differ");
  const std::vector<double> scale = parent_scales(sk, pose);
  for (int j = 0; j < m.size(); ++j) {
    const Joint& jt = m.joints[j];
    Eigen::Quaterniond local = Eigen::Quaterniond::Identity();
    switch (jt.type) {
      case JointType::Fixed: continue;
      case JointType::Hinge: local = Eigen::Quaterniond(Eigen::AngleAxisd(q[jt.iq], jt.axis)); break;
      case JointType::Slide:
        pose[j].translation = ((jt.origin_translation + jt.axis * q[jt.iq]) / scale[j]).cast<float>();
        continue;
      case JointType::Free:
        pose[j].translation =
            ((jt.origin_translation + jt.origin_rotation * Eigen::Vector3d(q.segment<3>(jt.iq))) / scale[j])
                .cast<float>();
        local = Eigen::Quaterniond(q[jt.iq + 6], q[jt.iq + 3], q[jt.iq + 4], q[jt.iq + 5]);
        break;
      case JointType::Ball: local = Eigen::Quaterniond(q[jt.iq + 3], q[jt.iq], q[jt.iq + 1], q[jt.iq + 2]); break;
    }
    pose[j].rotation = (jt.origin_rotation * local.normalized()).normalized().cast<float>();
  }
}

PoseSkeletonResult pose_skeleton(const Skeleton& sk, std::span<const Transform> start,
                                 std::span<const JointTarget> targets, const PoseSkeletonOptions& o) {
  SkeletonModelOptions mo;
  mo.root_translates = o.root_translates;
  const Model model = model_from_skeleton(sk, start, mo);
  Problem problem;
  for (const JointTarget& t : targets) {
    if (t.joint < 0 || t.joint >= sk.size())
      throw InputError("", "target", "joint index " + std::to_string(t.joint) + " is not in the skeleton");
    Effector e;
    e.joint = t.joint;
    e.target_position = t.position;
    e.use_orientation = t.rotation.has_value();
    if (t.rotation) e.target_orientation = t.rotation->normalized();
    problem.effectors.push_back(e);
  }
  for (int j : o.locked) {
    if (j < 0 || j >= sk.size())
      throw InputError("", "lock", "joint index " + std::to_string(j) + " is not in the skeleton");
    problem.locked.push_back(j);
  }
  Eigen::VectorXd q(model.nq);
  configuration_from_pose(model, sk, start, q);
  problem.reference = q;  // redundant chains stay near the starting pose
  SolveOptions so;
  so.solver = o.solver;
  so.max_iterations = o.max_iterations;
  so.max_restarts = 0;
  double size = 0;
  for (const Joint& jt : model.joints) size += jt.origin_translation.norm();
  so.position_tolerance = std::max(1e-6 * size, 1e-9);
  Workspace ws;
  PoseSkeletonResult out;
  solve(model, problem, so, ws, q, out.result);
  out.pose.assign(start.begin(), start.end());
  pose_from_configuration(model, sk, q, out.pose);
  forward_kinematics(model, q, ws);
  for (const Effector& e : problem.effectors) out.reached.push_back(effector_position(ws, e));
  for (const Joint& jt : model.joints) out.translates.push_back(jt.type == JointType::Free);
  return out;
}

std::string residual_summary(const Skeleton& sk, std::span<const JointTarget> targets, const Result& result) {
  std::string out = std::string(to_string(result.status)) + " after " + std::to_string(result.iterations) +
                    " iterations; residual ";
  for (size_t i = 0; i < targets.size() && i < result.errors.size(); ++i) {
    if (i) out += ", ";
    out += sk.names[targets[i].joint] + " " + std::to_string(result.errors[i].position);
    if (targets[i].rotation) out += " (" + std::to_string(result.errors[i].orientation) + " rad)";
  }
  return out;
}

}  // namespace animkit::ik
