#pragma once
// Node constraints as the glTF extension VRMC_node_constraint 1.0 describes them: a node's
// rotation driven by another node's — aimed at it, rolled with it about one axis, or copying its
// rotation — with a weight from the node's rest rotation. The description a file carries (glTF
// node indices); procedural/node_constraint.h evaluates it, after the animation and before the
// springs.
#include "animkit/core/transform.h"

namespace animkit {

struct NodeConstraint {
  enum class Kind { Roll, Aim, Rotation };
  int node = -1;  ///< the destination: the node whose rotation the constraint sets
  Kind kind = Kind::Rotation;
  int source = -1;  ///< the node it follows
  /// Roll: the axis rolled about (0 X, 1 Y, 2 Z). Aim: the axis pointed at the source
  /// (0 +X, 1 −X, 2 +Y, 3 −Y, 4 +Z, 5 −Z).
  int axis = 0;
  float weight = 1;  ///< 0: the rest rotation, 1: the constrained one
  bool operator==(const NodeConstraint&) const = default;
};

}  // namespace animkit
