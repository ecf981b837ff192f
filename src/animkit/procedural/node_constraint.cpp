#include "animkit/procedural/node_constraint.h"

#include <functional>

#include "animkit/core/error.h"
#include "animkit/procedural/rotation.h"
#include "animkit/procedural/subtree.h"

namespace animkit::procedural {
namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

// The rotation of a world matrix (its columns divided by their lengths, the first one flipped
// when the matrix mirrors), as three.js's Matrix4.decompose gives it.
Quaterniond rotation_of(const Mat4& m) {
  Matrix3d r = m.topLeftCorner<3, 3>().cast<double>();
  Vector3d s = r.colwise().norm();
  if (r.determinant() < 0) s.x() = -s.x();
  for (int c = 0; c < 3; ++c)
    if (s[c] != 0) r.col(c) /= s[c];
  return Quaterniond(r).normalized();
}

}  // namespace

NodeConstraintModel::NodeConstraintModel(const Scene& scene) {
  const Skeleton& s = scene.skeleton;
  parents = s.parents;
  const size_t n = static_cast<size_t>(s.size());
  auto joint_of = [&](int node) {
    const int j = node >= 0 && static_cast<size_t>(node) < scene.joint_of_node.size() ? scene.joint_of_node[node] : -1;
    if (j < 0)
      throw InputError(scene.source, "nodes[" + std::to_string(node) + "].extensions.VRMC_node_constraint",
                       "the node is not in the skeleton");
    return j;
  };
  std::vector<Constraint> all;
  std::vector<int> of_joint(n, -1);
  for (const NodeConstraint& c : scene.constraints) {
    Constraint k;
    k.kind = c.kind;
    k.joint = joint_of(c.node);
    k.source = joint_of(c.source);
    k.parent = parents[k.joint];
    k.weight = c.weight;
    if (c.kind == NodeConstraint::Kind::Aim)
      k.axis = Vector3d::Unit(c.axis / 2) * (c.axis % 2 ? -1.0 : 1.0);
    else if (c.kind == NodeConstraint::Kind::Roll)
      k.axis = Vector3d::Unit(std::clamp(c.axis, 0, 2));
    k.rest = s.rest[k.joint].rotation.cast<double>().normalized();
    k.source_rest = s.rest[k.source].rotation.cast<double>().normalized();
    of_joint[k.joint] = static_cast<int>(all.size());
    all.push_back(k);
  }
  // Dependencies first (three-vrm's order): the constrained joints from the root to the source,
  // and to the parent for an aim.
  std::vector<char> state(all.size(), 0);
  std::function<void(size_t)> visit = [&](size_t i) {
    if (state[i] == 2) return;
    if (state[i] == 1)
      throw InputError(scene.source, "extensions.VRMC_node_constraint", "the node constraints form a cycle");
    state[i] = 1;
    std::vector<int> deps = {all[i].source};
    if (all[i].kind == NodeConstraint::Kind::Aim && all[i].parent >= 0) deps.push_back(all[i].parent);
    for (int d : deps)
      for (int a = d; a >= 0; a = parents[a])
        if (of_joint[a] >= 0) visit(static_cast<size_t>(of_joint[a]));
    state[i] = 2;
    constraints.push_back(all[i]);
  };
  for (size_t i = 0; i < all.size(); ++i) visit(i);
  const std::vector<std::vector<int>> children = detail::children_of(parents);
  for (Constraint& k : constraints) {
    k.first_refresh = static_cast<unsigned>(refresh_list.size());
    detail::append_below(children, k.joint, nullptr, refresh_list);
    k.refreshes = static_cast<unsigned>(refresh_list.size()) - k.first_refresh;
  }
}

void apply_constraints(const NodeConstraintModel& model, std::span<Transform> locals, std::span<Mat4> world) {
  for (const NodeConstraintModel::Constraint& k : model.constraints) {
    Quaterniond target;
    const Quaterniond source = locals[k.source].rotation.cast<double>().normalized();
    switch (k.kind) {
      case NodeConstraint::Kind::Rotation: target = k.rest * (k.source_rest.conjugate() * source); break;
      case NodeConstraint::Kind::Roll: {
        const Quaterniond delta = k.rest.conjugate() * source * k.source_rest.conjugate() * k.rest;
        const Vector3d turned = delta * k.axis;
        target = k.rest * detail::from_to(turned, k.axis) * delta;
        break;
      }
      case NodeConstraint::Kind::Aim: {
        const Quaterniond parent = k.parent >= 0 ? rotation_of(world[k.parent]) : Quaterniond::Identity();
        const Mat4 at = k.parent >= 0 ? Mat4(world[k.parent] * locals[k.joint].matrix()) : locals[k.joint].matrix();
        const Vector3d from = parent * (k.rest * k.axis);
        const Vector3d d = (world[k.source].col(3).head<3>() - at.col(3).head<3>()).cast<double>();
        const double len = d.norm();
        target = len > 0 ? parent.conjugate() * detail::from_to(from, d / len) * parent * k.rest : k.rest;
        break;
      }
    }
    const Quaterniond q = k.rest.slerp(k.weight, target.normalized()).normalized();
    locals[k.joint].rotation = q.cast<float>();
    world[k.joint] = k.parent >= 0 ? Mat4(world[k.parent] * locals[k.joint].matrix()) : locals[k.joint].matrix();
    for (unsigned r = 0; r < k.refreshes; ++r) {
      const int j = model.refresh_list[k.first_refresh + r];
      world[j] = world[model.parents[j]] * locals[j].matrix();
    }
  }
}

}  // namespace animkit::procedural
