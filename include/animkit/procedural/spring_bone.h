#pragma once
// Spring-bone secondary motion as VRMC_springBone 1.0 specifies it, in the job style: a
// SpringBoneModel built once from a scene's springs (immutable), a SpringBoneState per playing
// instance, and step() once a frame after the animation is posed. Each bone (a joint and the
// next joint of its chain) keeps its tail's position; a step is the specification's Verlet
// update — inertia (current − previous tail, in the center node's space, × (1 − drag)),
// stiffness towards the rest direction under the parent's current orientation, gravity,
// the bone's length kept, the colliders of the spring's groups pushed out of — then the bone
// is turned from its rest rotation by the smallest rotation that points it at its tail.
// Double precision throughout; no allocation in step().
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "animkit/core/transform.h"
#include "animkit/scene/scene.h"

namespace animkit::procedural {

class SpringBoneModel {
 public:
  struct Bone {
    int joint = -1, child = -1, parent = -1;  ///< skeleton joints (parent: -1 for a root)
    int center = -1;                          ///< skeleton joint of the spring's center, or -1
    double hit_radius = 0, stiffness = 1, gravity_power = 0, drag = 0.5;
    Eigen::Vector3d gravity_dir{0, -1, 0};
    Eigen::Vector3d axis;          ///< the child's rest position in the bone's space, normalised
    Eigen::Vector3d child_offset;  ///< that position (the bone's rest length and direction)
    Eigen::Vector3d rest_axis;     ///< the axis through the rest local matrix, normalised (in the parent's space)
    Eigen::Quaterniond rest_rotation;
    Eigen::Matrix3d rest_inverse_linear;  ///< the inverse of the bone's rest local matrix: linear part

    Eigen::Vector3d rest_inverse_translation;
    unsigned first_collider = 0, colliders = 0;  ///< range in collider_list
    unsigned first_refresh = 0, refreshes = 0;   ///< range in refresh_list
    unsigned first_path = 0, path = 0;           ///< joints from the bone down to the child (in path_list)
  };
  struct Collider {
    int joint = -1;
    bool capsule = false;
    bool moving = false;  ///< on a spring bone or below one: placed anew at each bone's turn
    Eigen::Vector3d offset, tail;
    double radius = 0;
  };

  SpringBoneModel() = default;
  /// The scene's springs (Scene::springs, as read and checked from VRMC_springBone).
  /// InputError naming the scene's file for a spring node that is not a joint.
  explicit SpringBoneModel(const Scene& scene);

  bool empty() const { return bones.empty(); }

  /// Rounds of collision per bone and step. 1 is the specification's (and three-vrm's): each
  /// collider pushes the tail out once and the bone's length is restored after each push, which
  /// can leave the tail a little inside a collider it was pushed out of (a few percent of the
  /// radius where a collider sits close to the bone). More rounds repeat push and length until
  /// no collider holds the tail (or the rounds run out).
  int collision_passes = 1;

  std::vector<Bone> bones;  ///< in evaluation order: parents before children
  std::vector<Collider> colliders;
  std::vector<unsigned> collider_list;  ///< per bone, its spring's colliders in group order
  std::vector<int> refresh_list;        ///< per bone, the joints below it to re-pose after it turns
  std::vector<int> path_list;
  std::vector<int> parents;  ///< the skeleton's
};

struct SpringBoneState {
  std::vector<Eigen::Vector3d> current_tail, previous_tail;   ///< per bone, in its center's space
  std::vector<Eigen::Vector3d> collider_head, collider_tail;  ///< scratch: colliders in world space
  bool ready() const { return !current_tail.empty(); }
};

/// Every chain at rest on the posed frame (`locals` and the joint world matrices `world`, as
/// local_to_model gives them): each spring bone turned to its rest rotation (in `locals`, and
/// `world` re-posed below it), its tail where the bone then points, no velocity — as
/// three-vrm's reset(). Also after a teleport, so that a jump of the character does not whip
/// its chains.
void reset(const SpringBoneModel& model, SpringBoneState& state, std::span<Transform> locals, std::span<Mat4> world);

/// One step of `dt` seconds (dt ≤ 0 or not finite: nothing moves). `locals` and `world` are the
/// posed frame (local TRS and joint world matrices); the spring bones' rotations in `locals`
/// and the world matrices of the spring bones and everything below them are rewritten. The
/// state must have been reset() for this model.
void step(const SpringBoneModel& model, SpringBoneState& state, double dt, std::span<Transform> locals,
          std::span<Mat4> world);

}  // namespace animkit::procedural
