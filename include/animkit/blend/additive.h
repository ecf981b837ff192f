#pragma once
// Additive clips: a clip expressed as its difference from a reference pose, to be layered over
// another motion (BlendingJob::additive_layers), as three.js's AnimationUtils.makeClipAdditive
// and ozz-animation's additive animation builder make them.
#include <span>
#include <vector>

#include "animkit/clips/clip.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit::blend {

/// `clip` made additive against `reference` (local TRS per joint, e.g. reference_pose()):
/// translations t − t_ref, rotations q_ref⁻¹·q (so that q_ref·Δq = q), scales s / s_ref
/// (component-wise; a zero reference component leaves the scale as it is). CUBICSPLINE tangents
/// are transformed alike (they are linear in the values). Morph-weight tracks are left out
/// (`dropped` counts them when given). Sample the result into identity transforms
/// (std::vector<Transform>(n)): joints without tracks then add nothing.
Clip make_additive(const Clip& clip, std::span<const Transform> reference, int* dropped = nullptr);

/// The local pose of `skeleton` with `clip` sampled at time t (the rest pose where the clip
/// has no track): the usual reference of make_additive (three.js takes the clip's first frame).
std::vector<Transform> reference_pose(const Skeleton& skeleton, const Clip& clip, float t);

}  // namespace animkit::blend
