#pragma once
// Spring bones as the glTF extension VRMC_springBone 1.0 describes them: chains of nodes that
// swing after the body (hair, tails, ears, strips of cloth), sphere and capsule colliders on
// nodes, gathered in groups a chain collides with, and an optional center node whose motion the
// chain's inertia ignores. This is the description a file carries (glTF node indices, the
// extension's parameters); procedural/spring_bone.h simulates it.
#include <string>
#include <vector>

#include "animkit/core/transform.h"

namespace animkit {

struct SpringCollider {
  enum class Shape { Sphere, Capsule };
  int node = -1;
  Shape shape = Shape::Sphere;
  Vec3 offset = Vec3::Zero();  ///< the sphere's centre, or the capsule's head, in the node's space
  float radius = 0;
  Vec3 tail = Vec3::Zero();  ///< the capsule's other end, in the node's space
  bool operator==(const SpringCollider&) const = default;
};

struct SpringColliderGroup {
  std::string name;
  std::vector<int> colliders;  ///< indices into SpringBones::colliders
  bool operator==(const SpringColliderGroup&) const = default;
};

/// A joint of a chain and the parameters of the bone from it to the next joint (the last
/// joint of a chain only marks where the last bone ends: its parameters are not used).
struct SpringJoint {
  int node = -1;
  float hit_radius = 0;
  float stiffness = 1;
  float gravity_power = 0;
  Vec3 gravity_dir = Vec3(0, -1, 0);
  float drag_force = 0.5f;  ///< the specification's default (three-vrm takes 0.4 when a file leaves it out)
  bool operator==(const SpringJoint&) const = default;
};

struct Spring {
  std::string name;
  std::vector<SpringJoint> joints;   ///< each below the one before it (not necessarily its child)
  std::vector<int> collider_groups;  ///< indices into SpringBones::groups
  int center = -1;                   ///< a node (the first joint or one of its ancestors), or -1: the world
  bool operator==(const Spring&) const = default;
};

struct SpringBones {
  std::vector<SpringCollider> colliders;
  std::vector<SpringColliderGroup> groups;
  std::vector<Spring> springs;
  bool empty() const { return colliders.empty() && groups.empty() && springs.empty(); }
  bool operator==(const SpringBones&) const = default;
};

}  // namespace animkit
