#pragma once
// The bridge between animkit's float skeletons (glTF, BVH, procedural) and the double-precision
// IK model: joint j of the model is joint j of the skeleton.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "animkit/ik/model.h"
#include "animkit/ik/problem.h"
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
Model model_from_skeleton(const Skeleton& skeleton, std::span<const Transform> pose = {},
                          const SkeletonModelOptions& options = {});

/// q for the local transforms `pose` (rotations relative to the rest, hinges by their twist
/// about the axis, free translations relative to the placement). `q` must have model.nq values.
void configuration_from_pose(const Model& model, const Skeleton& skeleton, std::span<const Transform> pose,
                             Eigen::Ref<Eigen::VectorXd> q);

/// Writes q back into `pose` (rotations of every moving joint, translations of free joints);
/// scales and other translations are left as they are.
void pose_from_configuration(const Model& model, const Skeleton& skeleton, const Eigen::Ref<const Eigen::VectorXd>& q,
                             std::span<Transform> pose);

/// A world position (and optionally rotation) that a skeleton joint's origin must reach.
struct JointTarget {
  int joint = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::optional<Eigen::Quaterniond> rotation;  ///< the joint's world rotation (unit)
};

struct PoseSkeletonOptions {
  Solver solver = Solver::DampedLeastSquares;
  bool root_translates = false;
  std::vector<int> locked;  ///< joints held at their starting rotation
  int max_iterations = 200;
};

struct PoseSkeletonResult {
  std::vector<Transform> pose;            ///< the solved local transforms
  Result result;                          ///< status, iterations, per-target errors
  std::vector<Eigen::Vector3d> reached;   ///< per target: where its joint ended up
  std::vector<unsigned char> translates;  ///< per joint: a free joint (its translation was solved)
};

/// Poses `skeleton` from `start` (its local transforms) so that the targets' joints reach them:
/// the IK that `animkit ik` runs. Redundant chains stay near the start (a pull towards it), no
/// random restarts (deterministic), tolerances relative to the skeleton's size (so centimetre
/// BVH and metre glTF agree). InputError for a target or lock outside the skeleton.
PoseSkeletonResult pose_skeleton(const Skeleton& skeleton, std::span<const Transform> start,
                                 std::span<const JointTarget> targets, const PoseSkeletonOptions& options = {});

/// "unreachable after 200 iterations; residual LeftHand 983.85, Head 0.01 (0.2 rad)": the status
/// and every target's remaining error, for a message about targets not met.
std::string residual_summary(const Skeleton& skeleton, std::span<const JointTarget> targets, const Result& result);

}  // namespace animkit::ik
