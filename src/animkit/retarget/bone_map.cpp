#include "animkit/retarget/bone_map.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <nlohmann/json.hpp>
#include <tuple>
#include <unordered_map>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/json_input.h"
#include "animkit/core/text.h"

namespace animkit::retarget {

const std::vector<std::string>& humanoid_bones() {
  static const std::vector<std::string> bones = {
      "hips",          "spine",         "chest",         "upperChest",     "neck",          "head",
      "leftShoulder",  "leftUpperArm",  "leftLowerArm",  "leftHand",       "rightShoulder", "rightUpperArm",
      "rightLowerArm", "rightHand",     "leftUpperLeg",  "leftLowerLeg",   "leftFoot",      "leftToes",
      "rightUpperLeg", "rightLowerLeg", "rightFoot",     "rightToes"};
  return bones;
}

namespace {
using Bones = std::vector<std::pair<std::string, std::vector<std::string>>>;

// Both sides of a limb from one pattern: "%" becomes the side's word in each spelling given.
void limb(Bones& b, const char* bone, const std::string& left, const std::string& right) {
  b.push_back({std::string("left") + bone, {left}});
  b.push_back({std::string("right") + bone, {right}});
}

BonePreset make(std::string name, std::string description, Bones torso,
                std::vector<std::tuple<const char*, std::string, std::string>> limbs) {
  BonePreset p{std::move(name), std::move(description), std::move(torso)};
  for (const auto& [bone, l, r] : limbs) limb(p.bones, bone, l, r);
  return p;
}
}  // namespace

// CMU's BVH conversion and Mixamo name the limbs alike (they differ in the spine).
const std::vector<std::tuple<const char*, std::string, std::string>> kMixamoStyleLimbs = {
    {"Shoulder", "LeftShoulder", "RightShoulder"}, {"UpperArm", "LeftArm", "RightArm"},
    {"LowerArm", "LeftForeArm", "RightForeArm"},   {"Hand", "LeftHand", "RightHand"},
    {"UpperLeg", "LeftUpLeg", "RightUpLeg"},       {"LowerLeg", "LeftLeg", "RightLeg"},
    {"Foot", "LeftFoot", "RightFoot"},             {"Toes", "LeftToeBase", "RightToeBase"}};

const std::vector<BonePreset>& bone_presets() {
  static const std::vector<BonePreset> presets = {
      make("cmu", "CMU mocap as converted to BVH by cgspeed (and the ASF/AMC bone names mapped alike)",
           {{"hips", {"Hips"}},
            {"spine", {"LowerBack"}},
            {"chest", {"Spine"}},
            {"upperChest", {"Spine1"}},
            {"neck", {"Neck"}},
            {"head", {"Head"}}},
           kMixamoStyleLimbs),
      make("mixamo", "Adobe Mixamo characters and motions (mixamorig:*, with or without the prefix)",
           {{"hips", {"Hips"}},
            {"spine", {"Spine"}},
            {"chest", {"Spine1"}},
            {"upperChest", {"Spine2"}},
            {"neck", {"Neck"}},
            {"head", {"Head"}}},
           kMixamoStyleLimbs),
      make("bandai-namco", "Bandai Namco Research Motiondataset (bones along +X)",
           {{"hips", {"Hips"}}, {"spine", {"Spine"}}, {"chest", {"Chest"}}, {"neck", {"Neck"}}, {"head", {"Head"}}},
           {{"Shoulder", "Shoulder_L", "Shoulder_R"},
            {"UpperArm", "UpperArm_L", "UpperArm_R"},
            {"LowerArm", "LowerArm_L", "LowerArm_R"},
            {"Hand", "Hand_L", "Hand_R"},
            {"UpperLeg", "UpperLeg_L", "UpperLeg_R"},
            {"LowerLeg", "LowerLeg_L", "LowerLeg_R"},
            {"Foot", "Foot_L", "Foot_R"},
            {"Toes", "Toes_L", "Toes_R"}}),
      make("biovision", "Biovision-style names (Collar, Shoulder, Elbow, Wrist, Hip, Knee, Ankle): MocapBank, "
                        "MotionBuilder exports",
           {{"hips", {"Hips"}},
            {"spine", {"Ab", "Chest"}},
            {"chest", {"Chest2", "Chest"}},
            {"neck", {"Neck"}},
            {"head", {"Head"}}},
           {{"Shoulder", "LeftCollar", "RightCollar"},
            {"UpperArm", "LeftShoulder", "RightShoulder"},
            {"LowerArm", "LeftElbow", "RightElbow"},
            {"Hand", "LeftWrist", "RightWrist"},
            {"UpperLeg", "LeftHip", "RightHip"},
            {"LowerLeg", "LeftKnee", "RightKnee"},
            {"Foot", "LeftAnkle", "RightAnkle"},
            {"Toes", "LeftToes", "RightToes"}}),
      make("acclaim", "Acclaim ASF skeletons as CMU's mocap database names their bones (lfemur, rhumerus, ...)",
           {{"hips", {"root"}},
            {"spine", {"lowerback"}},
            {"chest", {"upperback"}},
            {"upperChest", {"thorax"}},
            {"neck", {"lowerneck"}},
            {"head", {"head"}}},
           {{"Shoulder", "lclavicle", "rclavicle"},
            {"UpperArm", "lhumerus", "rhumerus"},
            {"LowerArm", "lradius", "rradius"},
            {"Hand", "lwrist", "rwrist"},
            {"UpperLeg", "lfemur", "rfemur"},
            {"LowerLeg", "ltibia", "rtibia"},
            {"Foot", "lfoot", "rfoot"},
            {"Toes", "ltoes", "rtoes"}}),
      make("cesium", "the Khronos sample characters CesiumMan and RiggedFigure",
           {{"hips", {"torso_joint_1", "Skeleton_torso_joint_1"}},
            {"spine", {"torso_joint_2", "Skeleton_torso_joint_2"}},
            {"chest", {"torso_joint_3"}},
            {"neck", {"neck_joint_1", "Skeleton_neck_joint_1"}},
            {"head", {"neck_joint_2", "Skeleton_neck_joint_2"}}},
           {{"UpperArm", "arm_joint_L_1", "arm_joint_R_1"},
            {"LowerArm", "arm_joint_L_2", "arm_joint_R_2"},
            {"Hand", "arm_joint_L_3", "arm_joint_R_3"},
            {"UpperLeg", "leg_joint_L_1", "leg_joint_R_1"},
            {"LowerLeg", "leg_joint_L_2", "leg_joint_R_2"},
            {"Foot", "leg_joint_L_3", "leg_joint_R_3"},
            {"Toes", "leg_joint_L_5", "leg_joint_R_5"}}),
  };
  return presets;
}

// CesiumMan names its arm joints unlike RiggedFigure (Skeleton_arm_joint_L__4_ is the upper
// arm): candidates added here keep the table above readable.
namespace {
const std::vector<std::pair<std::string, std::string>> kCesiumArms = {
    {"leftUpperArm", "Skeleton_arm_joint_L__4_"}, {"leftLowerArm", "Skeleton_arm_joint_L__3_"},
    {"leftHand", "Skeleton_arm_joint_L__2_"},     {"rightUpperArm", "Skeleton_arm_joint_R"},
    {"rightLowerArm", "Skeleton_arm_joint_R__2_"}, {"rightHand", "Skeleton_arm_joint_R__3_"}};

// A joint name without a namespace prefix ("mixamorig:Hips" → "Hips").
std::string_view unprefixed(std::string_view name) {
  const size_t colon = name.rfind(':');
  return colon == std::string_view::npos ? name : name.substr(colon + 1);
}

// Joint by exact name, else by name without a namespace prefix (first match).
int find_joint(const Skeleton& s, std::string_view name) {
  const int exact = s.find(name);
  if (exact >= 0) return exact;
  for (int j = 0; j < s.size(); ++j)
    if (unprefixed(s.names[j]) == name) return j;
  return -1;
}

bool is_core(const HumanoidJoints& h) {
  for (const char* b : {"hips", "leftUpperLeg", "rightUpperLeg", "leftLowerLeg", "rightLowerLeg"})
    if (h.find(b) < 0) return false;
  return h.find("spine") >= 0 || h.find("chest") >= 0 || h.find("head") >= 0;
}
}  // namespace

const BonePreset* find_bone_preset(std::string_view name) {
  for (const BonePreset& p : bone_presets())
    if (p.name == name) return &p;
  return nullptr;
}

int HumanoidJoints::find(std::string_view bone) const {
  for (const auto& [b, j] : bones)
    if (b == bone) return j;
  return -1;
}

HumanoidJoints apply_preset(const BonePreset& preset, const Skeleton& skeleton) {
  HumanoidJoints h{preset.name, {}};
  std::vector<bool> used(skeleton.size(), false);
  for (const auto& [bone, names] : preset.bones) {
    std::vector<std::string> candidates = names;
    if (preset.name == "cesium")
      for (const auto& [b, n] : kCesiumArms)
        if (b == bone) candidates.push_back(n);
    for (const std::string& n : candidates) {
      const int j = find_joint(skeleton, n);
      if (j >= 0 && !used[j]) {
        used[j] = true;
        h.bones.push_back({bone, j});
        break;
      }
    }
  }
  return h;
}

// ---------------------------------------------------------------------------------------------
// The guess by names and topology.
namespace {
enum class Side { None, Left, Right };

// Splits a name into lowercase words at separators, digits and lower→upper case changes
// ("LHipJoint" → l, hip, joint; "UpperArm_L" → upper, arm, l).
std::vector<std::string> words(std::string_view name) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(cur);
    cur.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalpha(c)) {
      flush();
      continue;
    }
    const bool upper = std::isupper(c);
    // A capital starts a word unless it continues a run of capitals that is not followed by a
    // lowercase letter ("LHip": "L" then "Hip").
    if (upper && !cur.empty()) {
      const bool prev_upper = std::isupper(static_cast<unsigned char>(name[i - 1]));
      const bool next_lower = i + 1 < name.size() && std::islower(static_cast<unsigned char>(name[i + 1]));
      if (!prev_upper || next_lower) flush();
    }
    cur.push_back(static_cast<char>(std::tolower(c)));
  }
  flush();
  return out;
}

// Limb words that an 'l' or 'r' may be glued to, as Acclaim's bones are named ("lfemur",
// "rhumerus").
bool limb_word(std::string_view w) {
  for (const char* k : {"femur", "tibia", "foot", "toe", "toes", "clavicle", "humerus", "radius", "wrist", "hand",
                        "fingers", "thumb", "hip", "knee", "ankle", "shoulder", "elbow", "arm", "leg", "collar",
                        "thigh", "shin", "calf", "forearm", "upleg", "uparm", "heel", "ball"})
    if (w == k) return true;
  return false;
}

Side side_of(std::string_view name) {
  for (const std::string& w : words(unprefixed(name))) {
    if (w == "left" || w == "l" || w == "lft") return Side::Left;
    if (w == "right" || w == "r" || w == "rt" || w == "rgt") return Side::Right;
    // Glued prefixes: "leftarm", "lfemur".
    for (const auto& [prefix, side] : {std::pair{"left", Side::Left}, std::pair{"right", Side::Right}})
      if (w.size() > std::strlen(prefix) && w.starts_with(prefix)) return side;
    if (w.size() > 1 && (w[0] == 'l' || w[0] == 'r') && limb_word(std::string_view(w).substr(1)))
      return w[0] == 'l' ? Side::Left : Side::Right;
  }
  return Side::None;
}

struct Topology {
  const Skeleton& s;
  std::vector<std::vector<int>> children;
  std::vector<Eigen::Vector3d> rest_world;
  std::vector<int> leaves;  // leaves in each subtree
  explicit Topology(const Skeleton& sk) : s(sk), children(sk.size()), rest_world(sk.size()), leaves(sk.size(), 0) {
    std::vector<Eigen::Quaterniond> rot(sk.size());
    for (int j = 0; j < sk.size(); ++j) {
      const Transform& t = sk.rest[j];
      const int p = sk.parents[j];
      if (p < 0) {
        rot[j] = t.rotation.cast<double>();
        rest_world[j] = t.translation.cast<double>();
      } else {
        children[p].push_back(j);
        rot[j] = rot[p] * t.rotation.cast<double>();
        rest_world[j] = rest_world[p] + rot[p] * t.translation.cast<double>();
      }
    }
    for (int j = sk.size() - 1; j >= 0; --j) {
      if (children[j].empty()) leaves[j] = 1;
      if (sk.parents[j] >= 0) leaves[sk.parents[j]] += leaves[j];
    }
  }
  bool is_end(int j) const {
    if (!children[j].empty()) return false;
    const std::vector<std::string> w = words(unprefixed(s.names[j]));
    return !w.empty() && (w.back() == "end" || w.back() == "site" || w.back() == "nub" || w.back() == "top");
  }
  double length(int a, int b) const { return (rest_world[a] - rest_world[b]).norm(); }
  // From `j` down the single-child path (into the child with the most leaves where it
  // branches when `through` is true) to a branching joint or a leaf; end sites left out.
  std::vector<int> chain(int j, bool through) const {
    std::vector<int> out;
    while (true) {
      if (is_end(j)) break;
      out.push_back(j);
      if (children[j].empty() || (!through && children[j].size() > 1)) break;
      j = *std::max_element(children[j].begin(), children[j].end(),
                            [&](int a, int b) { return leaves[a] < leaves[b]; });
    }
    return out;
  }
};

// Left/right of two limbs: by their names, else by the character's left (up × forward, with
// forward where its feet point), else by which lies at +X (glTF's characters face +Z).
std::pair<int, int> left_right(const Topology& t, int a, int b, const Eigen::Vector3d& forward) {
  const Side sa = side_of(t.s.names[a]), sb = side_of(t.s.names[b]);
  if (sa == Side::Left && sb != Side::Left) return {a, b};
  if (sb == Side::Left && sa != Side::Left) return {b, a};
  if (sa == Side::Right && sb != Side::Right) return {b, a};
  if (sb == Side::Right && sa != Side::Right) return {a, b};
  const Eigen::Vector3d left = forward.squaredNorm() > 0 ? Eigen::Vector3d::UnitY().cross(forward) : Eigen::Vector3d::UnitX();
  // Compared where the limbs end (their roots may coincide, as Acclaim's hip joints do).
  const Eigen::Vector3d ea = t.rest_world[t.chain(a, true).back()], eb = t.rest_world[t.chain(b, true).back()];
  return (ea - eb).dot(left) >= 0 ? std::pair{a, b} : std::pair{b, a};
}

// A leg's chain and where its thigh starts in it: the two longest consecutive bones.
struct Leg {
  std::vector<int> chain;
  size_t thigh = 0;
};
Leg leg_of(const Topology& t, int root) {
  Leg l{t.chain(root, true), 0};
  double best = -1;
  for (size_t i = 0; i + 2 < l.chain.size(); ++i) {
    const double len = t.length(l.chain[i], l.chain[i + 1]) + t.length(l.chain[i + 1], l.chain[i + 2]);
    if (len > best) best = len, l.thigh = i;
  }
  return l;
}
}  // namespace

HumanoidJoints guess_humanoid(const Skeleton& skeleton) {
  HumanoidJoints h{"names", {}};
  if (skeleton.size() == 0) return h;
  const Topology t(skeleton);
  // The hips: the first joint (parents first) with three branches that each hold a chain of at
  // least three joints.
  int hips = -1;
  for (int j = 0; j < skeleton.size() && hips < 0; ++j) {
    int long_branches = 0;
    for (int c : t.children[j])
      if (t.chain(c, true).size() >= 3) ++long_branches;
    if (long_branches >= 3) hips = j;
  }
  if (hips < 0) return h;
  std::vector<int> branches = t.children[hips];
  std::erase_if(branches, [&](int c) { return t.chain(c, true).size() < 3; });
  // The spine holds the most leaves (arms, head); the legs are the two that reach lowest.
  std::sort(branches.begin(), branches.end(), [&](int a, int b) { return t.leaves[a] > t.leaves[b]; });
  const int spine_root = branches[0];
  std::vector<int> legs(branches.begin() + 1, branches.end());
  std::sort(legs.begin(), legs.end(), [&](int a, int b) {
    const std::vector<int> ca = t.chain(a, true), cb = t.chain(b, true);
    return t.rest_world[ca.back()].y() < t.rest_world[cb.back()].y();
  });
  if (legs.size() < 2) return h;
  h.bones.push_back({"hips", hips});
  // Forward: where the feet point (ankle → toe, horizontally), for sides the names do not give.
  Eigen::Vector3d forward = Eigen::Vector3d::Zero();
  for (int root : {legs[0], legs[1]}) {
    const Leg l = leg_of(t, root);
    if (l.thigh + 3 < l.chain.size()) {
      Eigen::Vector3d d = t.rest_world[l.chain[l.thigh + 3]] - t.rest_world[l.chain[l.thigh + 2]];
      d.y() = 0;
      forward += d;
    }
  }
  if (forward.norm() < 1e-9) forward.setZero();
  const auto [left_leg, right_leg] = left_right(t, legs[0], legs[1], forward);
  auto add_leg = [&](int root, const char* side) {
    const Leg l = leg_of(t, root);
    const std::vector<int>& c = l.chain;
    const size_t best = l.thigh;
    const std::string s = side;
    if (c.size() < 3) return;
    h.bones.push_back({s + "UpperLeg", c[best]});
    h.bones.push_back({s + "LowerLeg", c[best + 1]});
    h.bones.push_back({s + "Foot", c[best + 2]});
    if (best + 3 < c.size()) h.bones.push_back({s + "Toes", c[best + 3]});
  };
  add_leg(left_leg, "left");
  add_leg(right_leg, "right");
  // The spine up to the joint where the arms branch off.
  std::vector<int> spine = t.chain(spine_root, false);
  const int branch = spine.back();
  std::vector<int> up = t.children[branch];
  std::erase_if(up, [&](int c) { return t.is_end(c) || t.chain(c, false).empty(); });
  if (up.size() >= 3) {
    // The neck: the branch that rises highest above the branch point; the arms: the two
    // branches with the longest chains of the rest.
    std::sort(up.begin(), up.end(), [&](int a, int b) {
      return t.rest_world[t.chain(a, true).back()].y() > t.rest_world[t.chain(b, true).back()].y();
    });
    const int neck_root = up[0];
    std::vector<int> arms(up.begin() + 1, up.end());
    std::sort(arms.begin(), arms.end(),
              [&](int a, int b) { return t.chain(a, false).size() > t.chain(b, false).size(); });
    const char* torso[] = {"spine", "chest", "upperChest"};
    if (spine.size() == 1) {
      h.bones.push_back({"spine", spine[0]});
    } else if (spine.size() == 2) {
      h.bones.push_back({"spine", spine[0]});
      h.bones.push_back({"chest", spine[1]});
    } else {
      h.bones.push_back({torso[0], spine[0]});
      h.bones.push_back({torso[1], spine[1]});
      h.bones.push_back({torso[2], spine.back()});
    }
    const std::vector<int> neck = t.chain(neck_root, false);
    if (neck.size() >= 2) h.bones.push_back({"neck", neck.front()});
    h.bones.push_back({"head", neck.back()});
    const auto [left_arm, right_arm] = left_right(t, arms[0], arms[1], forward);
    auto add_arm = [&](int root, const char* side) {
      const std::vector<int> c = t.chain(root, false);
      if (c.size() < 3) return;
      // The hand ends the chain (where the fingers branch, or its last joint), moved back over
      // short finger bones.
      double longest = 0;
      for (size_t i = 1; i < c.size(); ++i) longest = std::max(longest, t.length(c[i - 1], c[i]));
      size_t hand = c.size() - 1;
      while (hand >= 2 && t.length(c[hand - 1], c[hand]) < 0.3 * longest) --hand;
      if (hand < 2) return;
      const std::string s = side;
      if (hand >= 3) h.bones.push_back({s + "Shoulder", c[hand - 3]});
      h.bones.push_back({s + "UpperArm", c[hand - 2]});
      h.bones.push_back({s + "LowerArm", c[hand - 1]});
      h.bones.push_back({s + "Hand", c[hand]});
    };
    add_arm(left_arm, "left");
    add_arm(right_arm, "right");
  } else {
    h.bones.push_back({"spine", spine.front()});
  }
  return h;
}

HumanoidJoints detect_humanoid(const Skeleton& skeleton) {
  HumanoidJoints best;
  for (const BonePreset& p : bone_presets()) {
    HumanoidJoints h = apply_preset(p, skeleton);
    if (is_core(h) && h.bones.size() > best.bones.size()) best = std::move(h);
  }
  if (!best.bones.empty()) return best;
  HumanoidJoints guess = guess_humanoid(skeleton);
  if (is_core(guess)) return guess;
  return {};
}

int BoneMap::target_of(int source_joint) const {
  for (const BonePair& p : pairs)
    if (p.source == source_joint) return p.target;
  return -1;
}

int BoneMap::source_of(int target_joint) const {
  for (const BonePair& p : pairs)
    if (p.target == target_joint) return p.source;
  return -1;
}

BoneMap compose(const HumanoidJoints& source, const HumanoidJoints& target) {
  BoneMap m;
  m.source_preset = source.preset;
  m.target_preset = target.preset;
  for (const std::string& bone : humanoid_bones()) {
    const int s = source.find(bone), t = target.find(bone);
    if (s >= 0 && t >= 0)
      m.pairs.push_back({s, t, bone});
    else if (s >= 0)
      m.unmatched.push_back(bone + ": no target joint");
    else if (t >= 0)
      m.unmatched.push_back(bone + ": no source joint");
  }
  std::sort(m.pairs.begin(), m.pairs.end(), [](const BonePair& a, const BonePair& b) { return a.source < b.source; });
  return m;
}

BoneMap parse_bone_map(const std::string& text, const std::string& file, const Skeleton& source,
                       const Skeleton& target) {
  const nlohmann::json j = detail::parse_json_document(text, file);
  if (!j.is_object() || !j.contains("map") || !j["map"].is_object())
    throw InputError(file, "map", "expected an object {\"map\": {\"SourceJoint\": \"TargetJoint\", ...}}");
  BoneMap m;
  m.source_preset = m.target_preset = "json";
  std::unordered_map<int, std::string> target_used;
  std::vector<std::string> problems;
  for (const auto& [key, value] : j["map"].items()) {
    const std::string where = "map." + key.substr(0, 200);
    if (!value.is_string()) throw InputError(file, where, "expected the target joint's name as a string");
    const std::string tname = value.get<std::string>();
    const int s = source.find(key), t = target.find(tname);
    if (s < 0) problems.push_back(where + ": source " + unknown_name_message("joint", key, source.names));
    if (t < 0) problems.push_back(where + ": target " + unknown_name_message("joint", tname, target.names));
    if (s < 0 || t < 0) continue;
    if (const auto it = target_used.find(t); it != target_used.end())
      throw InputError(file, where,
                       "target joint \"" + tname.substr(0, 200) + "\" is mapped twice (also from \"" + it->second + "\")");
    target_used[t] = key;
    m.pairs.push_back({s, t, ""});
  }
  if (!problems.empty()) {
    std::string msg = problems.size() == 1 ? problems[0] : std::to_string(problems.size()) + " unknown joints: ";
    if (problems.size() > 1)
      for (size_t i = 0; i < problems.size() && i < 10; ++i) msg += (i ? "; " : "") + problems[i];
    throw InputError(file, "map", msg);
  }
  if (m.pairs.empty()) throw InputError(file, "map", "the map pairs no joints");
  std::sort(m.pairs.begin(), m.pairs.end(), [](const BonePair& a, const BonePair& b) { return a.source < b.source; });
  // Label the pairs with humanoid bones where the source is a known humanoid (for leg lengths).
  const HumanoidJoints h = detect_humanoid(source);
  for (BonePair& p : m.pairs)
    for (const auto& [bone, joint] : h.bones)
      if (joint == p.source) p.bone = bone;
  return m;
}

BoneMap make_bone_map(const std::string& spec, const Skeleton& source, const std::string& source_file,
                      const Skeleton& target, const std::string& target_file, const HumanoidJoints* source_vrm,
                      const HumanoidJoints* target_vrm) {
  if (spec.size() > 5 && (spec.ends_with(".json") || spec.find('/') != std::string::npos)) {
    const std::vector<unsigned char> bytes = read_file_bytes(spec);
    return parse_bone_map(std::string(bytes.begin(), bytes.end()), spec, source, target);
  }
  std::string src = spec, tgt = spec;
  if (const size_t colon = spec.find(':'); colon != std::string::npos) {
    src = spec.substr(0, colon);
    tgt = spec.substr(colon + 1);
  }
  auto side = [&](const std::string& name, const Skeleton& s, const std::string& file, const HumanoidJoints* vrm) {
    if (name == "vrm" || (name == "auto" && vrm && !vrm->bones.empty())) {
      if (!vrm || vrm->bones.empty())
        throw InputError(file, "--map vrm", "the file has no VRM humanoid (extensions.VRMC_vrm.humanoid)");
      return *vrm;
    }
    if (name == "auto") {
      HumanoidJoints h = detect_humanoid(s);
      if (h.bones.empty())
        throw InputError(file, "--map auto",
                         "found no humanoid (hips with two legs and a spine) by any preset or by names and "
                         "topology; give --map MAP.json");
      return h;
    }
    const BonePreset* p = find_bone_preset(name);
    if (!p) {
      std::vector<std::string> names;
      for (const BonePreset& q : bone_presets()) names.push_back(q.name);
      throw InputError("", "--map",
                       "\"" + name.substr(0, 200) + "\" is no preset, \"auto\", \"vrm\" or .json file (presets: " +
                           name_list(names) + ")");
    }
    HumanoidJoints h = apply_preset(*p, s);
    if (h.bones.empty()) throw InputError(file, "--map " + name, "the preset finds none of its joints");
    return h;
  };
  const HumanoidJoints hs = side(src, source, source_file, source_vrm), ht = side(tgt, target, target_file, target_vrm);
  BoneMap m = compose(hs, ht);
  if (m.pairs.empty())
    throw InputError(target_file, "--map " + spec.substr(0, 200),
                     "the two skeletons share no humanoid bone (source " + hs.preset + ", target " + ht.preset + ")");
  return m;
}

}  // namespace animkit::retarget
