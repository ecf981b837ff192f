#pragma once
// Retargeting: a clip of one skeleton played by another. Bone directions transfer, not local
// axes: each mapped target joint turns so that, in world space, the bone from it to its next
// mapped joint points where the source's corresponding bone points, and it twists about that
// bone as the source joint twists from its rest orientation. Rest poses may differ in anything
// (T-pose against A-pose, bones along +X against +Y, another facing): the difference is taken
// out once per joint at rest, along each chain from the hips out, so that twist carries over
// unchanged. Unmapped target joints keep their rest pose; the root's path is scaled by the
// ratio of leg lengths.
#include <string>
#include <vector>

#include "animkit/clips/clip.h"
#include "animkit/retarget/bone_map.h"
#include "animkit/scene/scene.h"

namespace animkit::retarget {

struct RetargetOptions {
  /// Target length per source length for the root's path; 0: the ratio of leg lengths (thigh
  /// and shin of the humanoid bones, else all mapped bones together).
  double scale = 0;
  std::string clip_name;  ///< the new clip's name; empty: the source clip's (made unique)
};

struct RetargetResult {
  Clip clip;  ///< on the target's joints: one key per source frame, at the source's times
  double scale = 1;
  std::vector<float> times;  ///< the source frames' times
  std::vector<int> roots;    ///< target joints whose translation the clip drives (mapped, no mapped ancestor)
};

/// Retargets `clip` of `source` onto `target` through `map`. The source frames are the clip's
/// key times (every track's, merged). Throws InputError (naming the source file) for a clip
/// with no keys or a map that pairs nothing; no NaN leaves it (rotations stay unit).
RetargetResult retarget_clip(const Scene& source, const Clip& clip, const Scene& target, const BoneMap& map,
                             const RetargetOptions& options = {});

/// How well bone directions carried over, measured independently of retarget_clip: both clips
/// sampled by the reference sampler and posed by FK at `times`; for each mapped pair and each
/// of its mapped children (the next mapped joint down each branch, both sides non-degenerate),
/// the angle between the source's and the target's bone in world space.
struct BoneDirectionError {
  std::string source, target;  ///< the bone's start joint on either side (child in `child_*`)
  std::string child_source, child_target;
  double median_deg = 0, max_deg = 0;
};
struct DirectionQuality {
  std::vector<BoneDirectionError> bones;
  double median_deg = 0;  ///< over every bone and frame
  double max_deg = 0;
};
DirectionQuality bone_direction_quality(const Scene& source, const Clip& source_clip, const Scene& target,
                                        const Clip& target_clip, const BoneMap& map, const std::vector<float>& times);

/// The mapped children of each mapped target joint: for pair i, the pairs that come next down
/// its branches (unmapped joints between them skipped). Shared by retargeting and measurement.
std::vector<std::vector<int>> mapped_children(const BoneMap& map, const Skeleton& target);

}  // namespace animkit::retarget
