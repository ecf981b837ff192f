#pragma once
// A visible body for a bare skeleton: a BVH (or any node hierarchy without a mesh) written to
// glTF shows nothing in most viewers, since they draw meshes, not nodes.
#include "animkit/scene/scene.h"

namespace animkit {

/// Adds a skinned stick figure over the scene's skeleton: one octahedral bone from each joint
/// to each of its children (wide end at the parent, a tenth of the bone long), rigidly bound to
/// the parent so that it turns with it, in a material of its own ("animkit_bones"); a root node
/// "stick_figure" holds the mesh and a skin over every joint that has children (leaves such as
/// End Sites are not bound; inverse bind matrices from the rest pose). Clips keep their targets. A scene without bones of non-zero length is left as it is
/// (returns false).
bool add_stick_figure(Scene& scene);

}  // namespace animkit
