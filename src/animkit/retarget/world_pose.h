#pragma once
// Private to the retarget module: world poses of a skeleton in double precision and the
// humanoid helpers that the transfer (retarget.cpp) and the contacts and limb IK (contacts.cpp)
// share.
#include <Eigen/Geometry>
#include <string>
#include <utility>
#include <vector>

#include "animkit/retarget/retarget.h"

namespace animkit::retarget::detail {

using Qd = Eigen::Quaterniond;
using V3 = Eigen::Vector3d;

// World rotations and positions of a skeleton's joints from local TRS (rotations composed as
// quaternions: exact for the uniform scales characters use; positions through the scales).
struct WorldPose {
  std::vector<Qd> rot;
  std::vector<V3> pos;
  std::vector<V3> scale;  // accumulated per-axis scale (for positions of children)
  void compute(const Skeleton& s, const std::vector<Transform>& locals) {
    const int n = s.size();
    rot.resize(n);
    pos.resize(n);
    scale.resize(n);
    for (int j = 0; j < n; ++j) {
      const Transform& t = locals[j];
      const int p = s.parents[j];
      const Qd q = t.rotation.cast<double>().normalized();
      if (p < 0) {
        rot[j] = q;
        pos[j] = t.translation.cast<double>();
        scale[j] = t.scale.cast<double>();
      } else {
        rot[j] = rot[p] * q;
        pos[j] = pos[p] + rot[p] * scale[p].cwiseProduct(t.translation.cast<double>());
        scale[j] = scale[p].cwiseProduct(t.scale.cast<double>());
      }
    }
  }
};

// The length of a chain of joints (sum of the distances between consecutive ones).
inline double chain_length(const std::vector<V3>& pos, const std::vector<int>& joints) {
  double len = 0;
  for (size_t i = 1; i < joints.size(); ++i) len += (pos[joints[i]] - pos[joints[i - 1]]).norm();
  return len;
}
// The source and target joints of a humanoid bone in the map, or -1.
inline std::pair<int, int> bone_pair(const BoneMap& map, const std::string& bone) {
  for (const BonePair& p : map.pairs)
    if (p.bone == bone) return {p.source, p.target};
  return {-1, -1};
}

// Thigh + shin of one side ("left"/"right") of the map's source skeleton (`source`) or its
// target, in `pose` (a pose of that skeleton); 0 when the map lacks the leg.
inline double leg_length(const BoneMap& map, const std::string& side, const WorldPose& pose, bool source) {
  const std::pair<int, int> a = bone_pair(map, side + "UpperLeg"), b = bone_pair(map, side + "LowerLeg"),
                            c = bone_pair(map, side + "Foot");
  if (a.first < 0 || b.first < 0 || c.first < 0) return 0;
  return source ? chain_length(pose.pos, {a.first, b.first, c.first})
                : chain_length(pose.pos, {a.second, b.second, c.second});
}

// Both: the source's leg (first) and the target's (second).
inline std::pair<double, double> leg_lengths(const BoneMap& map, const std::string& side, const WorldPose& src_rest,
                                             const WorldPose& tgt_rest) {
  return {leg_length(map, side, src_rest, true), leg_length(map, side, tgt_rest, false)};
}

/// Feet pinned at their contacts, hands put where the source's are (RetargetOptions::ik_feet,
/// ik_hands), in result.clip: one IK solve per frame that needs one (contacts.cpp).
void apply_limb_ik(const Scene& source, const Clip& clip, const Scene& target, const BoneMap& map,
                   const RetargetOptions& options, const std::vector<int>& rot_track,
                   const std::vector<std::vector<V3>>& src_hand_path, RetargetResult& result);

}  // namespace animkit::retarget::detail
