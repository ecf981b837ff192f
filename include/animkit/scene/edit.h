#pragma once
// Whole-scene edits: unit scaling, up-axis change, a pose made the scene's own.
#include <span>
#include <vector>

#include "animkit/scene/scene.h"

namespace animkit {

/// Multiplies every length by `s`: node translations (rest and animated, CUBICSPLINE tangents
/// too), mesh positions and morph position deltas, and the translations of inverse bind
/// matrices (so skins stay bound). Rotations and scales are unchanged.
void scale_scene(Scene& scene, float s);

/// Rotates the whole scene by `r` about the origin, applied at the roots: root rest transforms,
/// root translation/rotation tracks. Meshes follow through their nodes, skinned meshes through
/// their joints (inverse bind matrices stay as they are).
void rotate_scene(Scene& scene, const Quat& r);

/// The rotation taking a Z-up frame to animkit's and glTF's Y-up frame (−90° about X).
Quat z_up_to_y_up();

/// The skeleton joints whose nodes no skin uses (helper nodes such as "Z_UP" or "Armature",
/// mesh holders): what posing a skinned character should leave where it is. Empty when the
/// scene has no skins (then every node is a joint of the character).
std::vector<int> joints_outside_skins(const Scene& scene);

/// The skins' root joints: joints a skin uses whose parent it does not (a character's hips or
/// pelvis: turning one moves the whole body, feet and all). Empty without skins.
std::vector<int> skin_root_joints(const Scene& scene);

/// What posing a skinned character should hold still (`animkit ik`'s defaults): the joints no
/// skin uses unless `move_helpers`, and the skins' root joints unless `move_root` — so that a
/// hand reaches its target without helper nodes turning or the feet sliding. Sorted, unique;
/// empty without skins.
std::vector<int> held_joints(const Scene& scene, bool move_helpers, bool move_root);

/// The skeleton's local transforms in the bind pose: each joint a skin uses placed where its
/// inverse bind matrix says it was bound (the first skin that lists it), the others at rest
/// relative to their parents. Skinned meshes posed so show their vertices as stored.
std::vector<Transform> bind_pose(const Scene& scene);

/// The skeleton's local transforms at time t of `clip` (clamped; nullptr: the rest pose).
std::vector<Transform> sample_skeleton_pose(const Scene& scene, const Clip* clip, float t);

/// A copy of `scene` whose joints rest at `locals` (the node matrices of the joints that moved
/// replaced by the TRS), its clips kept and one single-key clip `clip_name` added last holding
/// that pose — rotations of every joint,
/// translations of the roots and of the joints `source_clip` translates — so that writers keep
/// it both as the rest pose and as an animation. Everything else is kept.
Scene scene_with_pose(const Scene& scene, std::span<const Transform> locals, const Clip* source_clip,
                      const std::string& clip_name);

}  // namespace animkit
