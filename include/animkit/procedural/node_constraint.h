#pragma once
// Node constraints as VRMC_node_constraint 1.0 specifies them (and three-vrm evaluates them):
// each constrained node's rotation is set from its rest rotation towards the constrained one by
// its weight (slerp), after the animation and before the springs, in the order of their
// dependencies. Aim: the smallest turn that points the node's aim axis at the source (in world
// space, under the parent's current orientation). Roll: the source's turn from its rest, seen
// in the node's rest frame, reduced to its twist about the roll axis. Rotation: the source's
// turn from its rest, applied to the node's rest.
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "animkit/core/transform.h"
#include "animkit/scene/scene.h"

namespace animkit::procedural {

class NodeConstraintModel {
 public:
  struct Constraint {
    NodeConstraint::Kind kind = NodeConstraint::Kind::Rotation;
    int joint = -1, source = -1, parent = -1;         ///< skeleton joints
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< the roll axis, or the signed aim axis
    double weight = 1;
    Eigen::Quaterniond rest, source_rest;
    unsigned first_refresh = 0, refreshes = 0;  ///< the joints below it (in refresh_list)
  };

  NodeConstraintModel() = default;
  /// The scene's constraints (Scene::constraints) in the order they are evaluated; InputError
  /// for a constraint that is not on skeleton joints or a cycle.
  explicit NodeConstraintModel(const Scene& scene);
  bool empty() const { return constraints.empty(); }

  std::vector<Constraint> constraints;
  std::vector<int> refresh_list;
  std::vector<int> parents;
};

/// Evaluates every constraint on the posed frame: the constrained joints' rotations in `locals`,
/// and the world matrices of them and everything below them in `world`.
void apply_constraints(const NodeConstraintModel& model, std::span<Transform> locals, std::span<Mat4> world);

}  // namespace animkit::procedural
