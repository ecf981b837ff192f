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
  /// Pin each target foot (ankle) where the source's foot stands still on the floor (contacts:
  /// detect_foot_contacts), by IK on that leg's hip, knee and ankle (ik::pose_skeleton, DLS),
  /// the ankle keeping its retargeted orientation; eased in and out over `ik_ease` frames.
  bool ik_feet = false;
  /// Put each target hand where the source's hand is (scaled as the root's path), by IK on
  /// that arm's shoulder, elbow and wrist.
  bool ik_hands = false;
  int ik_ease = 5;
};

/// Where a source foot stands. A joint stands when it is within 5% of the leg's length (thigh +
/// shin) above the lowest it gets in the take and moves horizontally slower than 35% of the
/// leg's length per second; per frame the foot stands on its ankle (1) when the ankle stands,
/// else on its toe (2, heel off) when the toe does, else not (0). Gaps shorter than 3 frames
/// are filled, contacts shorter than 3 frames dropped.
struct FootContacts {
  std::string bone;  ///< "leftFoot" or "rightFoot"
  int source = -1, target = -1;          ///< the ankle (the humanoid foot bone)
  int toe_source = -1, toe_target = -1;  ///< the toe, when the map has it
  std::vector<unsigned char> contact;    ///< per frame: 0, 1 (ankle) or 2 (toe)
};
/// The feet among the map's humanoid bones (leftFoot, rightFoot with their legs), at `times`.
std::vector<FootContacts> detect_foot_contacts(const Scene& source, const Clip& clip, const BoneMap& map,
                                               const std::vector<float>& times);

struct RetargetResult {
  Clip clip;  ///< on the target's joints: one key per source frame, at the source's times
  double scale = 1;
  std::vector<float> times;  ///< the source frames' times
  std::vector<int> roots;    ///< target joints whose translation the clip drives (mapped, no mapped ancestor)
  std::vector<FootContacts> contacts;  ///< with ik_feet: the contacts pinned
  int ik_frames = 0, ik_unreached = 0;  ///< IK solves run, and those that ended beyond the tolerance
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

/// Foot sliding: each foot's mean horizontal speed of the joint it stands on (ankle or toe, as
/// `contacts` marks) between consecutive frames on the same joint, in leg lengths (thigh +
/// shin) per second, on the source and on the target.
struct FootSliding {
  std::string bone;
  int frames = 0;  ///< contact frames
  double source = 0, target = 0;
};
std::vector<FootSliding> foot_sliding(const Scene& source, const Clip& source_clip, const Scene& target,
                                      const Clip& target_clip, const BoneMap& map, const std::vector<float>& times,
                                      const std::vector<FootContacts>& contacts);

/// The mapped children of each mapped target joint: for pair i, the pairs that come next down
/// its branches (unmapped joints between them skipped). Shared by retargeting and measurement.
std::vector<std::vector<int>> mapped_children(const BoneMap& map, const Skeleton& target);

}  // namespace animkit::retarget
