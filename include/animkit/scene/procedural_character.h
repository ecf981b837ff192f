#pragma once
// The built-in default asset: a procedurally generated, rigged and animated character, so the
// whole pipeline (spline + quaternion tracks → FK → morph → skin → glTF) runs with no download.
#include "animkit/scene/scene.h"

namespace animkit {

struct CharacterOptions {
  int ring_segments = 16;       ///< vertices around each limb tube
  float ring_spacing = 0.025f;  ///< metres between rings along a limb
  float cycle_seconds = 1.0f;   ///< walk-cycle period
  int keys_per_cycle = 8;       ///< keyframes per cycle (plus the closing key)
};

/// A 21-joint humanoid (Y up, metres, facing +Z): one skinned mesh of limb tubes with smooth
/// weights (≤ 4 influences per vertex), a "Breathe" blend shape on the chest, and a looping
/// "Walk" clip: hips translation as a CUBICSPLINE track with natural-spline slopes, joint
/// rotations as CUBICSPLINE quaternion tracks with Catmull-Rom tangents, and the breathe
/// weight as a LINEAR weights track. Deterministic: the same options give the same scene.
Scene make_procedural_character(const CharacterOptions& options = {});

}  // namespace animkit
