#pragma once
// Whole-scene edits used by conversion: unit scaling, up-axis change, trimming.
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

}  // namespace animkit
