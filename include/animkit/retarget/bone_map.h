#pragma once
// Which joint of one skeleton plays which joint of another. Maps come from a JSON file, from
// presets that name the humanoid bones of the skeletons animkit ships tests for (CMU/cgspeed,
// Mixamo, Bandai-Namco, MocapBank, the Cesium characters), or from a guess by names and
// topology. Presets speak VRM 1.0's humanoid bone names ("hips", "leftUpperLeg", ...), so two
// presets compose into a map through the bones both name.
#include <string>
#include <string_view>
#include <vector>

#include "animkit/skeleton/skeleton.h"

namespace animkit::retarget {

/// VRM 1.0's humanoid bone names that presets use (torso, arms, legs; no fingers or eyes).
const std::vector<std::string>& humanoid_bones();

/// A skeleton's humanoid bones: bone name → candidate joint names, the first present wins.
struct BonePreset {
  std::string name;         ///< "cmu", "mixamo", ...
  std::string description;  ///< whose skeletons it names
  std::vector<std::pair<std::string, std::vector<std::string>>> bones;
};
const std::vector<BonePreset>& bone_presets();
/// The preset named so, or nullptr.
const BonePreset* find_bone_preset(std::string_view name);

/// A preset applied to one skeleton: humanoid bone → joint index (bones it cannot find left out).
struct HumanoidJoints {
  std::string preset;  ///< which preset, or "names" for the guess by names and topology
  std::vector<std::pair<std::string, int>> bones;
  int find(std::string_view bone) const;  ///< the joint of a humanoid bone, or -1
};
HumanoidJoints apply_preset(const BonePreset& preset, const Skeleton& skeleton);
/// The preset that names the most of this skeleton's humanoid bones (at least the hips, both
/// upper and lower legs and one spine or head bone), else the guess by names and topology
/// (guess_humanoid); empty `bones` when neither finds a humanoid.
HumanoidJoints detect_humanoid(const Skeleton& skeleton);
/// A guess by names and topology: each joint's name is split into a side (left/right, as
/// "Left", "L_", "_L", ".l", "_l" or "l" before a capital) and a part ("UpLeg", "Thigh",
/// "Knee", "Forearm", "Collar", ...), the parts ordered along each chain from the hips down
/// the hierarchy.
HumanoidJoints guess_humanoid(const Skeleton& skeleton);

/// One mapped pair.
struct BonePair {
  int source = -1, target = -1;  ///< joint indices in the source and target skeletons
  std::string bone;              ///< the humanoid bone it plays, or "" (a JSON map's pair)
};
/// A map between two skeletons, in the source's joint order.
struct BoneMap {
  std::vector<BonePair> pairs;
  std::string source_preset, target_preset;  ///< how it was made ("json" for a file)
  /// Humanoid bones one side names and the other lacks ("leftToes: no target joint").
  std::vector<std::string> unmatched;
  int target_of(int source_joint) const;  ///< -1 when unmapped
  int source_of(int target_joint) const;
};

/// The pairs of the bones both sides name.
BoneMap compose(const HumanoidJoints& source, const HumanoidJoints& target);

/// `spec` as --map takes it: "auto" (detect each side), "PRESET" (both sides that preset),
/// "SRC:TGT" (two presets, either may be "auto"), or a JSON file (`{"map": {"SourceJoint":
/// "TargetJoint", ...}}`). Throws InputError naming the file (or "--map") for an unknown preset,
/// a joint either skeleton lacks (with the closest names), a joint mapped twice, or a map that
/// pairs nothing; and when "auto" finds no humanoid in a skeleton.
/// `source_vrm` / `target_vrm`: a side's own humanoid when its file says which joint plays which
/// bone (a VRM's humanoid, Scene::humanoid as joints): "auto" takes it before any preset, and the
/// preset "vrm" names it (an error for a side without one).
BoneMap make_bone_map(const std::string& spec, const Skeleton& source, const std::string& source_file,
                      const Skeleton& target, const std::string& target_file, const HumanoidJoints* source_vrm = nullptr,
                      const HumanoidJoints* target_vrm = nullptr);
/// A JSON map's text (`file` names it in messages; JSON paths such as "map.LeftArm").
BoneMap parse_bone_map(const std::string& text, const std::string& file, const Skeleton& source,
                       const Skeleton& target);

}  // namespace animkit::retarget
