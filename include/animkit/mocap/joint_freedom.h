#pragma once
// What each joint of a solved skeleton may do. A skeleton file that says (an Acclaim ASF's
// dof) makes the solve keep to it: CMU's knees and elbows turn as hinges and its hip links not
// at all, where a ball joint each would let the knee swing about the hip–ankle line with the
// thigh's marker offsets turning back to hide it.
#include <Eigen/Core>
#include <vector>

#include "animkit/io/asf.h"
#include "animkit/io/load.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit::mocap {

/// A joint of the solved skeleton: a ball (any rotation), a hinge about `axis` (unit, in the
/// joint's rest frame) or fixed at its rest rotation. The root always translates and turns.
struct JointFreedom {
  enum class Kind : unsigned char { Ball, Hinge, Fixed };
  Kind kind = Kind::Ball;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
};

/// Per joint of `skeleton` (asf_to_scene's, matched by name): a bone with no rotational dof is
/// fixed, one with one a hinge about that local axis (its `axis` frame turned into the node's),
/// two or three a ball; joints the ASF does not name (the root, the bones' `_end` tips: the
/// root stays free, a tip is fixed) likewise.
std::vector<JointFreedom> asf_joint_freedoms(const AsfData& asf, const Skeleton& skeleton);

/// What the skeleton's file says of its joints: an ASF's dof (asf_joint_freedoms); empty (ball
/// joints) for the formats that say nothing (BVH channels are three rotations each, glTF none).
std::vector<JointFreedom> skeleton_joint_freedoms(const SkeletonSource& source);

}  // namespace animkit::mocap
