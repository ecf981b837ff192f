#pragma once
// Baking secondary motion into a clip: the scene posed by a clip frame by frame, the springs
// stepped after each frame, the spring bones' rotations written as tracks — what
// `animkit simulate` writes, so that any glTF viewer shows the motion.
#include <string>

#include "animkit/procedural/spring_bone.h"
#include "animkit/scene/scene.h"

namespace animkit::procedural {

struct SimulateOptions {
  double fps = 60;      ///< simulation and key rate
  double duration = 0;  ///< seconds from the clip's start; 0: the clip's duration
  double warmup = 0;    ///< seconds simulated on the first frame before the first key (chains settle)
  std::string name;     ///< the baked clip's name (default: the clip's)
  /// Past the clip's end: Loop (the default) replays it and bakes the body too; Clamp holds its
  /// last pose (what `pose` without --loop shows).
  Extrapolation extrapolation = Extrapolation::Loop;
};

/// `clip` (nullptr: the rest pose, which then needs a duration) with a LINEAR rotation track for
/// every node constraint's node (Scene::constraints, evaluated after the clip each frame) and
/// every spring bone, one key per frame from the clip's start to start + duration (both ends),
/// in place of any rotation track the clip had for them; its other tracks as they were — or,
/// when the duration runs past the end of a looping clip, baked at the same keys too. The
/// chains start at rest in the first frame (reset), are stepped by 1/fps at every frame, the
/// first included. InputError for a bad rate, duration or warm-up, or more than 64 million keys.
Clip bake_springs(const Scene& scene, const SpringBoneModel& model, const Clip* clip, const SimulateOptions& options);

}  // namespace animkit::procedural
