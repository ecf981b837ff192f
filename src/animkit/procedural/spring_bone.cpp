#include "animkit/procedural/spring_bone.h"

#include <algorithm>
#include <cmath>

#include "animkit/core/error.h"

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
// The smallest rotation taking unit vector a to unit vector b (opposite vectors: a half turn
// about an axis perpendicular to a).
Quaterniond from_to(const Vector3d& a, const Vector3d& b) {
  double r = a.dot(b) + 1;
  Quaterniond q;
  if (r < 1e-8) {
    r = 0;
    q = std::abs(a.x()) > std::abs(a.z()) ? Quaterniond(r, -a.y(), a.x(), 0) : Quaterniond(r, 0, -a.z(), a.y());
  } else {
    const Vector3d c = a.cross(b);
    q = Quaterniond(r, c.x(), c.y(), c.z());
  }
  return q.normalized();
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
  joints = static_cast<size_t>(s.size());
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
      b.rest_local = trs(s.rest[b.joint]);
      // The child's rest position in the bone's space, through any joints between them.
      std::vector<int> path;
      for (int a = b.child; a != b.joint; a = parents[a]) path.push_back(a);
      std::reverse(path.begin(), path.end());
      Matrix4d m = Matrix4d::Identity();
      for (int a : path) m = m * trs(s.rest[a]);
      b.child_offset = origin(m);
      b.axis = normalized_or_zero(b.child_offset);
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
  for (size_t i : order) {
    Bone b = bones[i];
    b.first_collider = static_cast<unsigned>(collider_list.size());
    b.colliders = static_cast<unsigned>(bone_colliders[i].size());
    collider_list.insert(collider_list.end(), bone_colliders[i].begin(), bone_colliders[i].end());
    // What to re-pose after the bone turns: the joints below it, not entering other bones
    // (they are posed at their own turn).
    b.first_refresh = static_cast<unsigned>(refresh_list.size());
    std::vector<char> inside(joints, 0);
    inside[b.joint] = 1;
    for (size_t j = b.joint + 1; j < joints; ++j) {
      const int p = parents[j];
      if (p < 0 || !inside[p]) continue;
      if (is_bone[j]) continue;
      inside[j] = 1;
      refresh_list.push_back(static_cast<int>(j));
    }
    b.refreshes = static_cast<unsigned>(refresh_list.size()) - b.first_refresh;
    sorted.push_back(b);
  }
  bones = std::move(sorted);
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
  for (size_t i = 0; i < model.bones.size(); ++i) {
    const SpringBoneModel::Bone& b = model.bones[i];
    set_rotation(model, b, world_of(world, b.parent), b.rest_rotation, locals, world);
    const Vector3d tail = point(world_of(world, b.joint), b.child_offset);
    const Vector3d t = b.center >= 0 ? point(affine_inverse(world_of(world, b.center)), tail) : tail;
    state.current_tail[i] = state.previous_tail[i] = t;
  }
}

void step(const SpringBoneModel& model, SpringBoneState& state, double dt, std::span<Transform> locals,
          std::span<Mat4> world) {
  if (!(dt > 0) || !std::isfinite(dt) || state.current_tail.size() != model.bones.size()) return;
  for (size_t i = 0; i < model.bones.size(); ++i) {
    const SpringBoneModel::Bone& b = model.bones[i];
    const Matrix4d P = world_of(world, b.parent);
    const Matrix4d Wb = P * trs(locals[b.joint]);
    const Vector3d head = origin(Wb);
    // The bone's length now: to the child as posed (through any joints between them).
    Matrix4d Wc = Wb;
    for (unsigned k = 0; k < b.path; ++k) Wc = Wc * trs(locals[model.path_list[b.first_path + k]]);
    const double length = (origin(Wc) - head).norm();
    // Verlet: inertia in the center's space, stiffness towards the rest direction under the
    // parent's current orientation, gravity in world space.
    const Matrix4d C = b.center >= 0 ? world_of(world, b.center) : Matrix4d::Identity();
    const Vector3d& cur = state.current_tail[i];
    const Vector3d& prev = state.previous_tail[i];
    const Vector3d rest_dir =
        normalized_or_zero(P.topLeftCorner<3, 3>() * normalized_or_zero(b.rest_local.topLeftCorner<3, 3>() * b.axis));
    Vector3d next = point(C, cur + (cur - prev) * (1 - b.drag));
    next += rest_dir * (b.stiffness * dt);
    next += b.gravity_dir * (b.gravity_power * dt);
    next = head + normalized_or_zero(next - head) * length;
    // Out of the colliders, the length kept after each push.
    for (int pass = 0, pushed = 1; pass < model.collision_passes && pushed; ++pass) {
    pushed = 0;
    for (unsigned k = 0; k < b.colliders; ++k) {
      const SpringBoneModel::Collider& c = model.colliders[model.collider_list[b.first_collider + k]];
      const Matrix4d M = world_of(world, c.joint);
      const Vector3d h = point(M, c.offset);
      Vector3d d = next - h;
      if (c.capsule) {
        const Vector3d seg = point(M, c.tail) - h;
        const double t = seg.dot(d), len2 = seg.squaredNorm();
        if (t > 0) d -= len2 <= t ? seg : Vector3d(seg * (t / len2));
      }
      const double dn = d.norm();
      const double dist = dn - c.radius - b.hit_radius;
      if (dist < 0 && dn > 0) {
        next += d / dn * (-dist);
        const Vector3d r = next - head;
        if (r.norm() > 0) next = head + r * (length / r.norm());
        pushed = 1;
      }
    }
    }
    state.previous_tail[i] = cur;
    state.current_tail[i] = b.center >= 0 ? point(affine_inverse(C), next) : next;
    // The bone from its rest rotation towards the tail.
    const Vector3d to = normalized_or_zero(point(affine_inverse(P * b.rest_local), next));
    set_rotation(model, b, P, (b.rest_rotation * from_to(b.axis, to)).normalized(), locals, world);
  }
}

}  // namespace animkit::procedural
