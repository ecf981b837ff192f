#pragma once
// The bridge between animkit's float skeletons (glTF, BVH, procedural) and the double-precision
// IK model: joint j of the model is joint j of the skeleton.
#include <span>

#include "animkit/ik/model.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit::ik {

struct SkeletonModelOptions {
  bool root_translates = false;  ///< roots become free joints (translation + rotation)
};

/// Every joint a ball joint (roots free if asked) placed at `pose`'s translation (default: the
/// rest pose) with the rest rotation as its placement, so q = identity is the rest rotation
/// and limits are relative to it; the swing–twist axis is the bone (towards the first child).
/// Parents' scales are folded into the bone lengths (exact for uniform scale). Change any
/// joint afterwards (type, axis, limits) and call model.finalize().
Model model_from_skeleton(const Skeleton& skeleton, std::span<const Transform> pose = {}, const SkeletonModelOptions& options = {});

/// q for the local transforms `pose` (rotations relative to the rest, hinges by their twist
/// about the axis, free translations relative to the placement). `q` must have model.nq values.
void configuration_from_pose(const Model& model, const Skeleton& skeleton, std::span<const Transform> pose,
                             Eigen::Ref<Eigen::VectorXd> q);

/// Writes q back into `pose` (rotations of every moving joint, translations of free joints);
/// scales and other translations are left as they are.
void pose_from_configuration(const Model& model, const Skeleton& skeleton, const Eigen::Ref<const Eigen::VectorXd>& q,
                             std::span<Transform> pose);

}  // namespace animkit::ik
