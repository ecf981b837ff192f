#include "animkit/procedural/spring_bone.h"

#include <algorithm>
#include <cmath>

#include "animkit/core/error.h"
#include "animkit/procedural/rotation.h"
#include "animkit/procedural/subtree.h"

namespace animkit::procedural {
namespace {

using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

Matrix4d trs(const Transform& t) { return t.matrix().cast<double>(); }
Vector3d point(const Matrix4d& m, const Vector3d& p) { return m.topLeftCorner<3, 3>() * p + m.col(3).head<3>(); }
Vector3d origin(const Matrix4d& m) { return m.col(3).head<3>(); }
Vector3d normalized_or_zero(const Vector3d& v) {
  const double n = v.norm();
  return n > 0 ? Vector3d(v / n) : Vector3d::Zero();
}
// The inverse of an affine matrix (the upper 3×3 by its full inverse: scale and shear allowed).
Matrix4d affine_inverse(const Matrix4d& m) {
  Matrix4d r = Matrix4d::Identity();
  const Matrix3d inv = m.topLeftCorner<3, 3>().inverse();
  r.topLeftCorner<3, 3>() = inv;
  r.col(3).head<3>() = -inv * m.col(3).head<3>();
  return r;
}
bool is_below(const std::vector<int>& parents, int joint, int ancestor) {
  for (int a = parents[joint]; a >= 0; a = parents[a])
    if (a == ancestor) return true;
  return false;
}

}  // namespace

SpringBoneModel::SpringBoneModel(const Scene& scene) {
  const Skeleton& s = scene.skeleton;
  parents = s.parents;
  const size_t joints = static_cast<size_t>(s.size());
  auto joint_of = [&](int node, const std::string& where) {
    const int j = node >= 0 && static_cast<size_t>(node) < scene.joint_of_node.size() ? scene.joint_of_node[node] : -1;
    if (j < 0) throw InputError(scene.source, where, "node " + std::to_string(node) + " is not in the skeleton");
    return j;
  };
  const std::string base = "extensions.VRMC_springBone";
  for (size_t i = 0; i < scene.springs.colliders.size(); ++i) {
    const SpringCollider& c = scene.springs.colliders[i];
    Collider col;
    col.joint = joint_of(c.node, base + ".colliders[" + std::to_string(i) + "].node");
    col.capsule = c.shape == SpringCollider::Shape::Capsule;
    col.offset = c.offset.cast<double>();
    col.tail = c.tail.cast<double>();
    col.radius = c.radius;
    colliders.push_back(col);
  }
  std::vector<char> is_bone(joints, 0);
  std::vector<std::vector<unsigned>> bone_colliders;
  for (size_t i = 0; i < scene.springs.springs.size(); ++i) {
    const Spring& sp = scene.springs.springs[i];
    const std::string where = base + ".springs[" + std::to_string(i) + "]";
    std::vector<unsigned> list;
    for (int g : sp.collider_groups)
      if (g >= 0 && static_cast<size_t>(g) < scene.springs.groups.size())
        for (int c : scene.springs.groups[g].colliders)
          if (c >= 0 && static_cast<size_t>(c) < colliders.size()) list.push_back(static_cast<unsigned>(c));
    const int center = sp.center >= 0 ? joint_of(sp.center, where + ".center") : -1;
    for (size_t k = 0; k + 1 < sp.joints.size(); ++k) {
      const SpringJoint& jp = sp.joints[k];
      Bone b;
      b.joint = joint_of(jp.node, where + ".joints[" + std::to_string(k) + "].node");
      b.child = joint_of(sp.joints[k + 1].node, where + ".joints[" + std::to_string(k + 1) + "].node");
      if (!is_below(parents, b.child, b.joint))
        throw InputError(scene.source, where + ".joints[" + std::to_string(k + 1) + "].node",
                         "is not below the joint before it");
      if (is_bone[b.joint])
        throw InputError(scene.source, where + ".joints[" + std::to_string(k) + "].node",
                         "is a joint of another spring");
      is_bone[b.joint] = 1;
      b.parent = parents[b.joint];
      b.center = center;
      b.hit_radius = jp.hit_radius;
      b.stiffness = jp.stiffness;
      b.gravity_power = jp.gravity_power;
      b.gravity_dir = jp.gravity_dir.cast<double>();
      b.drag = jp.drag_force;
      b.rest_rotation = s.rest[b.joint].rotation.cast<double>().normalized();
      const Matrix4d rest_local = trs(s.rest[b.joint]);
      const Matrix4d rest_inverse = affine_inverse(rest_local);
      b.rest_inverse_linear = rest_inverse.topLeftCorner<3, 3>();
      b.rest_inverse_translation = rest_inverse.col(3).head<3>();
      // The child's rest position in the bone's space, through any joints between them.
      std::vector<int> path;
      for (int a = b.child; a != b.joint; a = parents[a]) path.push_back(a);
      std::reverse(path.begin(), path.end());
      Matrix4d m = Matrix4d::Identity();
      for (int a : path) m = m * trs(s.rest[a]);
      b.child_offset = origin(m);
      b.axis = normalized_or_zero(b.child_offset);
      b.rest_axis = normalized_or_zero(rest_local.topLeftCorner<3, 3>() * b.axis);
      b.first_path = static_cast<unsigned>(path_list.size());
      b.path = static_cast<unsigned>(path.size());
      path_list.insert(path_list.end(), path.begin(), path.end());
      bones.push_back(b);
      bone_colliders.push_back(list);
    }
  }
  // Parents first (a chain runs down the skeleton, whose joints come after their parents).
  std::vector<size_t> order(bones.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return bones[a].joint < bones[b].joint; });
  std::vector<Bone> sorted;
  const std::vector<std::vector<int>> children = detail::children_of(parents);
  for (size_t i : order) {
    Bone b = bones[i];
    b.first_collider = static_cast<unsigned>(collider_list.size());
    b.colliders = static_cast<unsigned>(bone_colliders[i].size());
    collider_list.insert(collider_list.end(), bone_colliders[i].begin(), bone_colliders[i].end());
    // What to re-pose after the bone turns: the joints below it, not entering other bones
    // (they are posed at their own turn).
    b.first_refresh = static_cast<unsigned>(refresh_list.size());
    detail::append_below(children, b.joint, &is_bone, refresh_list);
    b.refreshes = static_cast<unsigned>(refresh_list.size()) - b.first_refresh;
    sorted.push_back(b);
  }
  bones = std::move(sorted);
  std::vector<char> moves(joints, 0);  // spring bones and what hangs below them
  for (const Bone& b : bones) moves[b.joint] = 1;
  for (size_t j = 0; j < joints; ++j)
    if (parents[j] >= 0 && moves[parents[j]]) moves[j] = 1;
  for (Collider& c : colliders) c.moving = moves[c.joint];
}

namespace {
Matrix4d world_of(std::span<const Mat4> world, int joint) {
  return joint >= 0 ? Matrix4d(world[joint].cast<double>()) : Matrix4d::Identity();
}

// A bone's new rotation into the pose, and everything below it re-posed (not entering other
// bones: they are posed at their own turn).
void set_rotation(const SpringBoneModel& model, const SpringBoneModel::Bone& b, const Matrix4d& P, const Quaterniond& q,
                  std::span<Transform> locals, std::span<Mat4> world) {
  Transform& local = locals[b.joint];
  local.rotation = q.cast<float>();
  world[b.joint] = (P * trs(local)).cast<float>();
  for (unsigned k = 0; k < b.refreshes; ++k) {
    const int j = model.refresh_list[b.first_refresh + k];
    world[j] = world[model.parents[j]] * locals[j].matrix();
  }
}
}  // namespace

void reset(const SpringBoneModel& model, SpringBoneState& state, std::span<Transform> locals, std::span<Mat4> world) {
  state.current_tail.resize(model.bones.size());
  state.previous_tail.resize(model.bones.size());
  state.collider_head.resize(model.colliders.size());
  state.collider_tail.resize(model.colliders.size());
  for (size_t i = 0; i < model.bones.size(); ++i) {
    const SpringBoneModel::Bone& b = model.bones[i];
    set_rotation(model, b, world_of(world, b.parent), b.rest_rotation, locals, world);
    const Vector3d tail = point(world_of(world, b.joint), b.child_offset);
    const Vector3d t = b.center >= 0 ? point(affine_inverse(world_of(world, b.center)), tail) : tail;
    state.current_tail[i] = state.previous_tail[i] = t;
  }
}

namespace {
// A joint's world matrix as its linear part and translation, in double.
struct Affine {
  Matrix3d linear = Matrix3d::Identity();
  Vector3d translation = Vector3d::Zero();
  Vector3d operator*(const Vector3d& p) const { return linear * p + translation; }
};
Affine affine_of(std::span<const Mat4> world, int joint) {
  Affine a;
  if (joint >= 0) {
    a.linear = world[joint].topLeftCorner<3, 3>().cast<double>();
    a.translation = world[joint].col(3).head<3>().cast<double>();
  }
  return a;
}
void place_collider(const SpringBoneModel::Collider& c, std::span<const Mat4> world, Vector3d& head, Vector3d& tail) {
  const Affine M = affine_of(world, c.joint);
  head = M * c.offset;
  if (c.capsule) tail = M * c.tail;
}
}  // namespace

void step(const SpringBoneModel& model, SpringBoneState& state, double dt, std::span<Transform> locals,
          std::span<Mat4> world) {
  if (!(dt > 0) || !std::isfinite(dt) || state.current_tail.size() != model.bones.size() ||
      state.collider_head.size() != model.colliders.size())
    return;
  // Colliders that no spring moves, placed once for the step.
  for (size_t c = 0; c < model.colliders.size(); ++c)
    if (!model.colliders[c].moving)
      place_collider(model.colliders[c], world, state.collider_head[c], state.collider_tail[c]);
  for (size_t i = 0; i < model.bones.size(); ++i) {
    const SpringBoneModel::Bone& b = model.bones[i];
    const Affine P = affine_of(world, b.parent);
    const Transform& local = locals[b.joint];
    const Vector3d head = P * local.translation.cast<double>();
    // The bone's length now: to the child as posed (through any joints between them).
    Vector3d child;
    if (b.path == 1) {
      const Transform& c = locals[model.path_list[b.first_path]];
      child = head + P.linear * (local.rotation.cast<double>() *
                                 local.scale.cast<double>().cwiseProduct(c.translation.cast<double>()));
    } else {
      Matrix4d W = Matrix4d::Identity();
      W.topLeftCorner<3, 3>() = P.linear;
      W.col(3).head<3>() = P.translation;
      W = W * trs(local);
      for (unsigned k = 0; k < b.path; ++k) W = W * trs(locals[model.path_list[b.first_path + k]]);
      child = origin(W);
    }
    const double length = (child - head).norm();
    // Verlet: inertia in the center's space, stiffness towards the rest direction under the
    // parent's current orientation, gravity in world space.
    const Affine C = affine_of(world, b.center);
    const Vector3d& cur = state.current_tail[i];
    const Vector3d& prev = state.previous_tail[i];
    const Vector3d rest_dir = normalized_or_zero(P.linear * b.rest_axis);
    Vector3d next = C * (cur + (cur - prev) * (1 - b.drag));
    next += rest_dir * (b.stiffness * dt);
    next += b.gravity_dir * (b.gravity_power * dt);
    next = head + normalized_or_zero(next - head) * length;
    // Out of the colliders, the length kept after each push.
    for (int pass = 0, pushed = 1; pass < model.collision_passes && pushed; ++pass) {
      pushed = 0;
      for (unsigned k = 0; k < b.colliders; ++k) {
        const unsigned ci = model.collider_list[b.first_collider + k];
        const SpringBoneModel::Collider& c = model.colliders[ci];
        if (c.moving) place_collider(c, world, state.collider_head[ci], state.collider_tail[ci]);
        const Vector3d& h = state.collider_head[ci];
        Vector3d d = next - h;
        if (c.capsule) {
          const Vector3d seg = state.collider_tail[ci] - h;
          const double t = seg.dot(d), len2 = seg.squaredNorm();
          if (t > 0) d -= len2 <= t ? seg : Vector3d(seg * (t / len2));
        }
        const double reach = c.radius + b.hit_radius, d2 = d.squaredNorm();
        if (!(d2 < reach * reach)) continue;  // clear of it (the usual case: no square root)
        const double dn = std::sqrt(d2);
        const double dist = dn - reach;
        if (dist < 0 && dn > 0) {
          next += d * (-dist / dn);
          const Vector3d r = next - head;
          const double rn = r.norm();
          if (rn > 0) next = head + r * (length / rn);
          pushed = 1;
        }
      }
    }
    state.previous_tail[i] = cur;
    if (b.center >= 0) {
      const Matrix3d inverse = C.linear.inverse();
      state.current_tail[i] = inverse * (next - C.translation);
    } else {
      state.current_tail[i] = next;
    }
    // The bone from its rest rotation towards the tail: the tail in the rest frame under the
    // parent (the inverse of parent × rest local).
    const Vector3d in_parent = P.linear.inverse() * (next - P.translation);
    const Vector3d to = normalized_or_zero(b.rest_inverse_linear * in_parent + b.rest_inverse_translation);
    const Quaterniond q = (b.rest_rotation * detail::from_to(b.axis, to)).normalized();
    Transform& out = locals[b.joint];
    out.rotation = q.cast<float>();
    const Matrix3d linear = P.linear * (q.toRotationMatrix() * local.scale.cast<double>().asDiagonal());
    Mat4& w = world[b.joint];
    w.topLeftCorner<3, 3>() = linear.cast<float>();
    w.col(3).head<3>() = head.cast<float>();
    w.row(3) = Eigen::RowVector4f(0, 0, 0, 1);
    for (unsigned k = 0; k < b.refreshes; ++k) {
      const int j = model.refresh_list[b.first_refresh + k];
      world[j] = world[model.parents[j]] * locals[j].matrix();
    }
  }
}

}  // namespace animkit::procedural
