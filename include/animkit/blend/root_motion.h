#pragma once
// Root motion: a clip's travel taken out of it. The root joint's horizontal translation and its
// turn about the vertical (+Y, glTF's up) become a separate track, and the clip plays in place:
// what a game drives its character controller with while the animation stays at the origin.
#include <vector>

#include "animkit/clips/clip.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit::blend {

struct RootMotion {
  int joint = -1;            ///< the root joint (its parent's frame is the one moved in)
  std::vector<float> times;  ///< the root's key times (its translation and rotation keys merged)
  /// Per time: the horizontal offset d (y = 0) and the turn ψ about +Y (radians, from the first
  /// key, unwrapped) with root(t) = (Ry(ψ), d) ∘ in_place root(t).
  std::vector<Vec3> offset;
  std::vector<float> yaw;
  /// The clip with the root's keys replaced (LINEAR, at `times`): its horizontal position is 0
  /// and it faces as at the first key; everything else as it was.
  Clip in_place;

  /// The root motion at time t (clamped; offset lerped, yaw lerped).
  Transform at(float t) const;
  /// Composes the root motion at t onto an in-place root transform: the original root.
  Transform apply(float t, const Transform& in_place_root) const;
};

/// Takes the root motion out of `clip`. `root` is the joint to take it from; -1: the joint
/// whose translation keys travel farthest horizontally. Throws InputError naming `file` when there is
/// no such joint or it has no keys. CUBICSPLINE root tracks are sampled at their keys (LINEAR).
RootMotion extract_root_motion(const Clip& clip, const Skeleton& skeleton, int root = -1,
                               const std::string& file = "");

}  // namespace animkit::blend
