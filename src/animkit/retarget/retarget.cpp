#include "animkit/retarget/retarget.h"

#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "animkit/core/error.h"
#include "animkit/ik/skeleton_ik.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit::retarget {

namespace {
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

double rest_size(const std::vector<V3>& pos) {
  if (pos.empty()) return 1;
  Eigen::AlignedBox3d box;
  for (const V3& p : pos) box.extend(p);
  const double d = box.diagonal().norm();
  return d > 0 && std::isfinite(d) ? d : 1;
}

// The rotation that best turns each `from[i]` onto `to[i]` (unit vectors): the smallest
// rotation for one pair, Wahba's problem (SVD) for more, identity for none.
Qd align(const std::vector<V3>& from, const std::vector<V3>& to) {
  if (from.empty()) return Qd::Identity();
  if (from.size() == 1) return Qd::FromTwoVectors(from[0], to[0]);
  Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < from.size(); ++i) b += to[i] * from[i].transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(b, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  const Eigen::Matrix3d r = svd.matrixU() * d * svd.matrixV().transpose();
  return Qd(r).normalized();
}

// The frames of a clip: every track's key times, merged.
std::vector<float> frame_times(const Clip& clip) {
  std::vector<float> t;
  for (const Track& tr : clip.tracks)
    if (tr.path != TrackPath::Weights) t.insert(t.end(), tr.times.begin(), tr.times.end());
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

std::vector<int> pair_of_target(const BoneMap& map, int n) {
  std::vector<int> of(n, -1);
  for (size_t i = 0; i < map.pairs.size(); ++i) of[map.pairs[i].target] = static_cast<int>(i);
  return of;
}

double chain_length(const std::vector<V3>& pos, const std::vector<int>& joints) {
  double len = 0;
  for (size_t i = 1; i < joints.size(); ++i) len += (pos[joints[i]] - pos[joints[i - 1]]).norm();
  return len;
}
// The source and target joints of a humanoid bone in the map, or -1.
std::pair<int, int> bone_pair(const BoneMap& map, const std::string& bone) {
  for (const BonePair& p : map.pairs)
    if (p.bone == bone) return {p.source, p.target};
  return {-1, -1};
}

// Thigh + shin of one side ("left"/"right") on the source (first) and the target (second); 0
// when the map lacks the leg.
std::pair<double, double> leg_lengths(const BoneMap& map, const std::string& side, const WorldPose& src_rest,
                                      const WorldPose& tgt_rest) {
  const auto [s0, t0] = bone_pair(map, side + "UpperLeg");
  const auto [s1, t1] = bone_pair(map, side + "LowerLeg");
  const auto [s2, t2] = bone_pair(map, side + "Foot");
  if (s0 < 0 || s1 < 0 || s2 < 0) return {0, 0};
  return {chain_length(src_rest.pos, {s0, s1, s2}), chain_length(tgt_rest.pos, {t0, t1, t2})};
}
}  // namespace

std::vector<FootContacts> detect_foot_contacts(const Scene& source, const Clip& clip, const BoneMap& map,
                                               const std::vector<float>& times) {
  const Skeleton& ss = source.skeleton;
  WorldPose rest, pose;
  rest.compute(ss, ss.rest);
  std::vector<FootContacts> feet;
  std::vector<double> legs;
  for (const char* side : {"left", "right"}) {
    const auto [s, t] = bone_pair(map, std::string(side) + "Foot");
    const auto [st, tt] = bone_pair(map, std::string(side) + "Toes");
    const double leg = leg_lengths(map, side, rest, rest).first;
    if (s < 0 || !(leg > 0)) continue;
    feet.push_back({std::string(side) + "Foot", s, t, st, tt, std::vector<unsigned char>(times.size(), 0)});
    legs.push_back(leg);
  }
  if (feet.empty() || times.empty()) return feet;
  const size_t n = times.size();
  // Per foot: the ankle's path and the toe's.
  std::vector<std::array<std::vector<V3>, 2>> path(feet.size());
  for (auto& p : path) p[0].resize(n), p[1].resize(n);
  std::vector<Transform> locals(ss.rest);
  std::vector<std::vector<float>> weights(ss.size());  // morph weights sampled, unused
  SamplingCursor cursor;
  for (size_t f = 0; f < n; ++f) {
    std::copy(ss.rest.begin(), ss.rest.end(), locals.begin());
    sample_clip(clip, times[f], Extrapolation::Clamp, cursor, locals, weights);
    pose.compute(ss, locals);
    for (size_t i = 0; i < feet.size(); ++i) {
      path[i][0][f] = pose.pos[feet[i].source];
      path[i][1][f] = pose.pos[feet[i].toe_source >= 0 ? feet[i].toe_source : feet[i].source];
    }
  }
  // Low (within 5% of the leg above the lowest it gets) and slow (35% of the leg per second).
  auto still = [&](const std::vector<V3>& p, double leg, std::vector<unsigned char>& out) {
    double floor = p[0].y();
    for (const V3& q : p) floor = std::min(floor, q.y());
    out.assign(n, 0);
    for (size_t f = 0; f < n; ++f) {
      const size_t a = f > 0 ? f - 1 : f, b = f + 1 < n ? f + 1 : f;
      const double dt = static_cast<double>(times[b]) - times[a];
      V3 d = p[b] - p[a];
      d.y() = 0;
      const double speed = dt > 0 ? d.norm() / dt : 0;
      out[f] = p[f].y() - floor <= 0.05 * leg && speed <= 0.35 * leg;
    }
  };
  std::vector<unsigned char> ankle, toe;
  for (size_t i = 0; i < feet.size(); ++i) {
    still(path[i][0], legs[i], ankle);
    still(path[i][1], legs[i], toe);
    std::vector<unsigned char>& c = feet[i].contact;
    for (size_t f = 0; f < n; ++f) c[f] = ankle[f] ? 1 : (feet[i].toe_source >= 0 && toe[f] ? 2 : 0);
    // Fill short gaps (with the anchor before them), then drop short contacts.
    for (size_t f = 0; f < n;) {
      size_t e = f;
      while (e < n && c[e] == 0) ++e;
      if (e > f && f > 0 && e < n && e - f < 3) std::fill(c.begin() + f, c.begin() + e, c[f - 1]);
      f = e > f ? e : f + 1;
    }
    for (size_t f = 0; f < n;) {
      size_t e = f;
      while (e < n && c[e] != 0) ++e;
      if (e > f && e - f < 3) std::fill(c.begin() + f, c.begin() + e, 0);
      f = e > f ? e : f + 1;
    }
  }
  return feet;
}

std::vector<FootSliding> foot_sliding(const Scene& source, const Clip& source_clip, const Scene& target,
                                      const Clip& target_clip, const BoneMap& map, const std::vector<float>& times,
                                      const std::vector<FootContacts>& contacts) {
  const Skeleton& ss = source.skeleton;
  const Skeleton& ts = target.skeleton;
  auto positions = [](const Skeleton& s, const std::vector<Transform>& locals, std::vector<Mat4>& lm,
                      std::vector<Mat4>& wm) {
    lm.resize(s.size());
    wm.resize(s.size());
    local_matrices(locals, lm);
    local_to_model(s.parents, lm, wm);
  };
  WorldPose src_rest, tgt_rest;
  src_rest.compute(ss, ss.rest);
  tgt_rest.compute(ts, ts.rest);
  std::vector<FootSliding> out;
  for (const FootContacts& c : contacts) {
    const std::string side = c.bone.substr(0, c.bone.size() - 4);
    const auto [ls, lt] = leg_lengths(map, side, src_rest, tgt_rest);
    out.push_back({c.bone, 0, 0, 0});
    if (!(ls > 0 && lt > 0) || c.target < 0) continue;
    std::vector<Transform> sl(ss.rest), tl(ts.rest);
    std::vector<std::vector<float>> weights(std::max(ss.size(), ts.size()));  // morph weights sampled, unused
    SamplingCursor cs, ct;
    std::vector<Mat4> lm, sw, tw;
    Eigen::Vector3f prev_s = Eigen::Vector3f::Zero(), prev_t = Eigen::Vector3f::Zero();
    double sum_s = 0, sum_t = 0;
    for (size_t f = 0; f < times.size() && f < c.contact.size(); ++f) {
      std::copy(ss.rest.begin(), ss.rest.end(), sl.begin());
      std::copy(ts.rest.begin(), ts.rest.end(), tl.begin());
      sample_clip_reference(source_clip, times[f], Extrapolation::Clamp, cs, sl, weights);
      sample_clip_reference(target_clip, times[f], Extrapolation::Clamp, ct, tl, weights);
      positions(ss, sl, lm, sw);
      positions(ts, tl, lm, tw);
      // The anchor: the ankle, or the toe while only the toe stands.
      const bool on_toe = c.contact[f] == 2 && c.toe_source >= 0 && c.toe_target >= 0;
      const int js = on_toe ? c.toe_source : c.source, jt = on_toe ? c.toe_target : c.target;
      const Eigen::Vector3f ps = sw[js].block<3, 1>(0, 3), pt = tw[jt].block<3, 1>(0, 3);
      if (f > 0 && c.contact[f] && c.contact[f] == c.contact[f - 1]) {
        const double dt = static_cast<double>(times[f]) - times[f - 1];
        Eigen::Vector3f ds = ps - prev_s, dq = pt - prev_t;
        ds.y() = dq.y() = 0;
        if (dt > 0) {
          sum_s += ds.norm() / dt / ls;
          sum_t += dq.norm() / dt / lt;
          ++out.back().frames;
        }
      }
      prev_s = ps;
      prev_t = pt;
    }
    if (out.back().frames > 0) {
      out.back().source = sum_s / out.back().frames;
      out.back().target = sum_t / out.back().frames;
    }
  }
  return out;
}

std::vector<std::vector<int>> mapped_children(const BoneMap& map, const Skeleton& target) {
  const std::vector<int> of = pair_of_target(map, target.size());
  std::vector<int> ancestor(target.size(), -1);  // nearest mapped proper ancestor's pair
  for (int k = 0; k < target.size(); ++k) {
    const int p = target.parents[k];
    ancestor[k] = p < 0 ? -1 : (of[p] >= 0 ? of[p] : ancestor[p]);
  }
  std::vector<std::vector<int>> children(map.pairs.size());
  for (int k = 0; k < target.size(); ++k)
    if (of[k] >= 0 && ancestor[k] >= 0) children[ancestor[k]].push_back(of[k]);
  return children;
}

namespace {
// The retargeted clip's pose at key f (one key per frame on every track it has).
void pose_at(const Skeleton& ts, const Clip& clip, size_t f, std::vector<Transform>& locals) {
  std::copy(ts.rest.begin(), ts.rest.end(), locals.begin());
  for (const Track& tr : clip.tracks) {
    const float* v = &tr.values[f * tr.width];
    if (tr.path == TrackPath::Rotation)
      locals[tr.target].rotation = Quat(v[3], v[0], v[1], v[2]).normalized();
    else if (tr.path == TrackPath::Translation)
      locals[tr.target].translation = Vec3(v[0], v[1], v[2]);
  }
}

// Feet pinned at their contacts, hands put where the source's are: one IK solve per frame that
// needs one, on the limbs' three joints (everything else locked), written back into the clip.
void apply_limb_ik(const Scene& source, const Clip& clip, const Scene& target, const BoneMap& map,
                   const RetargetOptions& options, const std::vector<int>& rot_track,
                   const std::vector<std::vector<V3>>& src_hand_path, RetargetResult& result) {
  const Skeleton& ts = target.skeleton;
  const size_t frames = result.times.size();
  struct Limb {
    int effector = -1;
    std::vector<int> joints;     // the three that move
    std::vector<double> weight;  // per frame, 0 = no IK
    std::vector<V3> goal;        // per frame (feet: filled once the poses are known)
    bool foot = false;
    const FootContacts* contact = nullptr;
  };
  std::vector<Limb> limbs;
  if (options.ik_feet) {
    result.contacts = detect_foot_contacts(source, clip, map, result.times);
    for (const FootContacts& c : result.contacts) {
      const std::string side = c.bone.substr(0, c.bone.size() - 4);
      const int a = bone_pair(map, side + "UpperLeg").second, b = bone_pair(map, side + "LowerLeg").second;
      if (a < 0 || b < 0 || c.target < 0) continue;
      Limb l;
      l.effector = c.target;
      l.joints = {a, b, c.target};
      l.foot = true;
      l.contact = &c;
      l.weight.assign(frames, 0);
      // Full weight in contact, easing linearly to 0 over `ik_ease` frames either side.
      const int ease = std::max(0, options.ik_ease);
      for (size_t f = 0; f < frames; ++f)
        if (c.contact[f])
          for (int d = -ease; d <= ease; ++d) {
            const long g = static_cast<long>(f) + d;
            if (g < 0 || g >= static_cast<long>(frames)) continue;
            const double w = 1.0 - static_cast<double>(std::abs(d)) / (ease + 1);
            l.weight[g] = std::max(l.weight[g], w);
          }
      limbs.push_back(std::move(l));
    }
  }
  if (options.ik_hands)
    for (int h = 0; h < 2; ++h) {
      const std::string side = h == 0 ? "left" : "right";
      const int a = bone_pair(map, side + "UpperArm").second, b = bone_pair(map, side + "LowerArm").second,
                c = bone_pair(map, side + "Hand").second;
      if (a < 0 || b < 0 || c < 0 || src_hand_path[h].size() != frames) continue;
      Limb l;
      l.effector = c;
      l.joints = {a, b, c};
      l.weight.assign(frames, 1);
      l.goal = src_hand_path[h];
      limbs.push_back(std::move(l));
    }
  if (limbs.empty()) return;

  std::vector<Transform> locals(ts.rest);
  WorldPose pose;
  // The feet's goals: where the retargeted ankle is, moved so that the joint the foot stands
  // on (ankle, or toe with the heel off) stays at its mean horizontal position over each
  // contact; easing frames take the nearest contact's spot in part. Heights are left as
  // retargeted.
  for (Limb& l : limbs) {
    if (!l.foot) continue;
    const FootContacts& fc = *l.contact;
    const int toe = fc.toe_target >= 0 ? fc.toe_target : fc.target;
    std::vector<V3> ankle(frames, V3::Zero()), toe_now(frames, V3::Zero());
    for (size_t f = 0; f < frames; ++f) {
      if (l.weight[f] <= 0) continue;
      pose_at(ts, result.clip, f, locals);
      pose.compute(ts, locals);
      ankle[f] = pose.pos[l.effector];
      toe_now[f] = pose.pos[toe];
    }
    l.goal = ankle;
    std::vector<size_t> claimed(frames, std::numeric_limits<size_t>::max());  // distance to the run that set it
    const std::vector<unsigned char>& c = fc.contact;
    const size_t ease = static_cast<size_t>(std::max(0, options.ik_ease));
    for (size_t f = 0; f < frames;) {
      if (!c[f]) {
        ++f;
        continue;
      }
      size_t e = f;
      while (e < frames && c[e] == c[f]) ++e;
      const std::vector<V3>& anchor = c[f] == 1 ? ankle : toe_now;
      V3 pin = V3::Zero();
      for (size_t g = f; g < e; ++g) pin += anchor[g];
      pin /= static_cast<double>(e - f);
      for (size_t g = f >= ease ? f - ease : 0; g < std::min(frames, e + ease); ++g) {
        const bool inside = g >= f && g < e;
        if (!inside && c[g]) continue;  // another contact's frame
        const size_t dist = inside ? 0 : (g < f ? f - g : g + 1 - e);
        if (dist >= claimed[g]) continue;
        claimed[g] = dist;
        const double w = inside ? 1.0 : l.weight[g];
        l.goal[g].x() = ankle[g].x() + w * (pin.x() - anchor[g].x());
        l.goal[g].z() = ankle[g].z() + w * (pin.z() - anchor[g].z());
      }
      f = e;
    }
  }
  std::vector<unsigned char> moving(ts.size(), 0);
  for (const Limb& l : limbs)
    for (int j : l.joints) moving[j] = 1;
  ik::PoseSkeletonOptions po;
  for (int j = 0; j < ts.size(); ++j)
    if (!moving[j]) po.locked.push_back(j);
  std::vector<ik::JointTarget> targets;
  std::vector<const Limb*> active;
  for (size_t f = 0; f < frames; ++f) {
    targets.clear();
    active.clear();
    pose_at(ts, result.clip, f, locals);
    pose.compute(ts, locals);
    for (const Limb& l : limbs) {
      if (l.weight[f] <= 0) continue;
      const V3 now = pose.pos[l.effector];
      const V3 goal = l.foot ? l.goal[f] : now + l.weight[f] * (l.goal[f] - now);
      targets.push_back({l.effector, goal, pose.rot[l.effector]});
      active.push_back(&l);
    }
    if (targets.empty()) continue;
    const ik::PoseSkeletonResult r = ik::pose_skeleton(ts, locals, targets, po);
    ++result.ik_frames;
    if (r.result.status != ik::Status::Converged) ++result.ik_unreached;
    for (const Limb* l : active)
      for (int j : l->joints) {
        if (rot_track[j] < 0) continue;
        Quat q = r.pose[j].rotation.normalized();
        if (!std::isfinite(q.w()) || !std::isfinite(q.x()) || !std::isfinite(q.y()) || !std::isfinite(q.z())) continue;
        float* v = &result.clip.tracks[rot_track[j]].values[f * 4];
        v[0] = q.x(), v[1] = q.y(), v[2] = q.z(), v[3] = q.w();
      }
  }
  // Keep each rotation track on one hemisphere from key to key.
  for (Track& tr : result.clip.tracks) {
    if (tr.path != TrackPath::Rotation) continue;
    for (size_t f = 1; f < frames; ++f) {
      float* a = &tr.values[(f - 1) * 4];
      float* b = &tr.values[f * 4];
      if (a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] < 0)
        for (int c = 0; c < 4; ++c) b[c] = -b[c];
    }
  }
}
}  // namespace

RetargetResult retarget_clip(const Scene& source, const Clip& clip, const Scene& target, const BoneMap& map,
                             const RetargetOptions& options) {
  const Skeleton& ss = source.skeleton;
  const Skeleton& ts = target.skeleton;
  if (map.pairs.empty()) throw InputError(source.source, "bone map", "the map pairs no joints");
  for (const BonePair& p : map.pairs)
    if (p.source < 0 || p.source >= ss.size() || p.target < 0 || p.target >= ts.size())
      throw InputError(source.source, "bone map", "a pair names a joint outside the skeletons");
  RetargetResult result;
  result.times = frame_times(clip);
  if (result.times.empty())
    throw InputError(source.source, "clip \"" + clip.name + "\"", "has no keys: there is no motion to retarget");

  WorldPose src_rest, tgt_rest;
  src_rest.compute(ss, ss.rest);
  tgt_rest.compute(ts, ts.rest);
  const double src_eps = 1e-6 * rest_size(src_rest.pos), tgt_eps = 1e-6 * rest_size(tgt_rest.pos);

  const size_t n_pairs = map.pairs.size();
  const std::vector<int> of = pair_of_target(map, ts.size());
  const std::vector<std::vector<int>> children = mapped_children(map, ts);
  // Each pair's usable children (a bone on both sides at rest) and the target bone in the
  // joint's own rest frame.
  std::vector<std::vector<int>> kids(n_pairs);
  std::vector<std::vector<V3>> local_bone(n_pairs);
  for (size_t i = 0; i < n_pairs; ++i) {
    const BonePair& p = map.pairs[i];
    for (int c : children[i]) {
      const BonePair& q = map.pairs[c];
      const V3 ds = src_rest.pos[q.source] - src_rest.pos[p.source];
      const V3 dt = tgt_rest.pos[q.target] - tgt_rest.pos[p.target];
      if (ds.norm() <= src_eps || dt.norm() <= tgt_eps) continue;
      kids[i].push_back(c);
      local_bone[i].push_back((tgt_rest.rot[p.target].conjugate() * dt).normalized());
    }
  }
  // The rest alignment, parents first: a pair inherits its mapped parent's and corrects it so
  // that its bones point as the source's do at rest.
  std::vector<int> parent_pair(n_pairs, -1);
  for (size_t i = 0; i < n_pairs; ++i)
    for (int c : children[i]) parent_pair[c] = static_cast<int>(i);
  std::vector<int> order(n_pairs);
  for (size_t i = 0; i < n_pairs; ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return map.pairs[a].target < map.pairs[b].target; });
  std::vector<Qd> alignment(n_pairs, Qd::Identity());
  std::vector<V3> from, to;
  for (int i : order) {
    const BonePair& p = map.pairs[i];
    const Qd inherited = parent_pair[i] >= 0 ? alignment[parent_pair[i]] : Qd::Identity();
    from.clear();
    to.clear();
    for (size_t c = 0; c < kids[i].size(); ++c) {
      from.push_back(inherited * tgt_rest.rot[p.target] * local_bone[i][c]);
      to.push_back((src_rest.pos[map.pairs[kids[i][c]].source] - src_rest.pos[p.source]).normalized());
    }
    alignment[i] = (align(from, to) * inherited).normalized();
  }

  // The root's path: scaled by the ratio of leg lengths.
  double scale = options.scale;
  if (!(scale > 0)) {
    double ls = 0, lt = 0;
    for (const char* side : {"left", "right"}) {
      std::vector<int> sj, tj;
      for (const char* part : {"UpperLeg", "LowerLeg", "Foot"})
        for (const BonePair& p : map.pairs)
          if (p.bone == std::string(side) + part) sj.push_back(p.source), tj.push_back(p.target);
      if (sj.size() == 3) ls += chain_length(src_rest.pos, sj), lt += chain_length(tgt_rest.pos, tj);
    }
    if (!(ls > src_eps && lt > tgt_eps)) {  // no legs named: every mapped bone
      ls = lt = 0;
      for (size_t i = 0; i < n_pairs; ++i)
        for (int c : kids[i]) {
          ls += (src_rest.pos[map.pairs[c].source] - src_rest.pos[map.pairs[i].source]).norm();
          lt += (tgt_rest.pos[map.pairs[c].target] - tgt_rest.pos[map.pairs[i].target]).norm();
        }
    }
    scale = ls > 0 && lt > 0 ? lt / ls : 1;
  }
  result.scale = scale;
  for (size_t i = 0; i < n_pairs; ++i)
    if (parent_pair[i] < 0) result.roots.push_back(map.pairs[i].target);
  std::sort(result.roots.begin(), result.roots.end());

  // The tracks: a rotation per mapped target joint, a translation per root.
  Clip& out = result.clip;
  out.name = options.clip_name.empty() ? clip.name : options.clip_name;
  if (options.clip_name.empty()) {
    auto taken = [&](const std::string& n) {
      return std::any_of(target.clips.begin(), target.clips.end(), [&](const Clip& c) { return c.name == n; });
    };
    if (out.name.empty()) out.name = "retargeted";
    const std::string base = out.name;
    for (int k = 2; taken(out.name); ++k) out.name = base + " (retargeted" + (k > 2 ? " " + std::to_string(k - 1) : "") + ")";
  }
  out.sample_period = clip.sample_period;
  const size_t frames = result.times.size();
  std::vector<int> rot_track(ts.size(), -1), pos_track(ts.size(), -1);
  for (int k = 0; k < ts.size(); ++k) {
    if (of[k] < 0) continue;
    Track tr;
    tr.target = k;
    tr.path = TrackPath::Rotation;
    tr.width = 4;
    tr.times = result.times;
    tr.values.reserve(frames * 4);
    rot_track[k] = static_cast<int>(out.tracks.size());
    out.tracks.push_back(std::move(tr));
    if (parent_pair[of[k]] < 0) {
      Track tt;
      tt.target = k;
      tt.path = TrackPath::Translation;
      tt.width = 3;
      tt.times = result.times;
      tt.values.reserve(frames * 3);
      pos_track[k] = static_cast<int>(out.tracks.size());
      out.tracks.push_back(std::move(tt));
    }
  }

  std::vector<Transform> src_locals(ss.rest);
  std::vector<std::vector<float>> weights(ss.size());  // morph weights sampled, unused
  SamplingCursor cursor;
  WorldPose src;
  std::vector<Qd> tgt_rot(ts.size());
  std::vector<Eigen::Affine3d> tgt_world(ts.size());
  std::vector<Qd> previous(ts.size(), Qd::Identity());
  // With ik_hands: where each source hand is, scaled as the root's path.
  std::vector<std::vector<V3>> src_hand_path(2);
  const int src_hands[2] = {bone_pair(map, "leftHand").first, bone_pair(map, "rightHand").first};
  for (size_t f = 0; f < frames; ++f) {
    std::copy(ss.rest.begin(), ss.rest.end(), src_locals.begin());
    sample_clip(clip, result.times[f], Extrapolation::Clamp, cursor, src_locals, weights);
    src.compute(ss, src_locals);
    if (options.ik_hands)
      for (int h = 0; h < 2; ++h)
        if (src_hands[h] >= 0) src_hand_path[h].push_back(scale * src.pos[src_hands[h]]);
    for (int k = 0; k < ts.size(); ++k) {
      const int p = ts.parents[k];
      const Transform& rest = ts.rest[k];
      Qd local_rot = rest.rotation.cast<double>().normalized();
      V3 local_pos = rest.translation.cast<double>();
      if (of[k] >= 0) {
        const int i = of[k];
        const BonePair& bp = map.pairs[i];
        // The source joint's turn from its rest orientation, applied to the aligned target rest.
        const Qd turn = src.rot[bp.source] * src_rest.rot[bp.source].conjugate();
        Qd world = (turn * alignment[i] * tgt_rest.rot[k]).normalized();
        // Then the bones put exactly where the source's point this frame (the source's unmapped
        // joints between two mapped ones may have moved them).
        from.clear();
        to.clear();
        for (size_t c = 0; c < kids[i].size(); ++c) {
          const V3 d = src.pos[map.pairs[kids[i][c]].source] - src.pos[bp.source];
          if (!(d.norm() > src_eps)) continue;
          from.push_back(world * local_bone[i][c]);
          to.push_back(d.normalized());
        }
        world = (align(from, to) * world).normalized();
        local_rot = p < 0 ? world : (tgt_rot[p].conjugate() * world).normalized();
        if (pos_track[k] >= 0) {
          const V3 wanted = scale * src.pos[bp.source];
          local_pos = p < 0 ? wanted : V3(tgt_world[p].inverse() * wanted);
        }
      }
      tgt_rot[k] = p < 0 ? local_rot : (tgt_rot[p] * local_rot).normalized();
      Eigen::Affine3d m = Eigen::Affine3d::Identity();
      m.translate(local_pos).rotate(local_rot).scale(rest.scale.cast<double>());
      tgt_world[k] = p < 0 ? m : tgt_world[p] * m;
      if (rot_track[k] >= 0) {
        if (f > 0 && previous[k].dot(local_rot) < 0) local_rot.coeffs() = -local_rot.coeffs();
        previous[k] = local_rot;
        std::vector<float>& v = out.tracks[rot_track[k]].values;
        for (int c = 0; c < 4; ++c) v.push_back(static_cast<float>(local_rot.coeffs()[c]));
      }
      if (pos_track[k] >= 0) {
        std::vector<float>& v = out.tracks[pos_track[k]].values;
        for (int c = 0; c < 3; ++c) v.push_back(static_cast<float>(local_pos[c]));
      }
    }
  }
  if (options.ik_feet || options.ik_hands)
    apply_limb_ik(source, clip, target, map, options, rot_track, src_hand_path, result);
  for (const Track& tr : out.tracks)
    for (float v : tr.values)
      if (!std::isfinite(v))
        throw InputError(source.source, "clip \"" + clip.name + "\"",
                         "retargeting gave a non-finite value (the source's motion holds one)");
  return result;
}

DirectionQuality bone_direction_quality(const Scene& source, const Clip& source_clip, const Scene& target,
                                        const Clip& target_clip, const BoneMap& map, const std::vector<float>& times) {
  const Skeleton& ss = source.skeleton;
  const Skeleton& ts = target.skeleton;
  const std::vector<std::vector<int>> children = mapped_children(map, ts);
  auto world_positions = [](const Skeleton& s, const std::vector<Transform>& locals, std::vector<Mat4>& lm,
                            std::vector<Mat4>& wm) {
    lm.resize(s.size());
    wm.resize(s.size());
    local_matrices(locals, lm);
    local_to_model(s.parents, lm, wm);
  };
  std::vector<Mat4> lm, src_w, tgt_w;
  world_positions(ss, ss.rest, lm, src_w);
  world_positions(ts, ts.rest, lm, tgt_w);
  auto size_of = [](const std::vector<Mat4>& w) {
    Eigen::AlignedBox3f box;
    for (const Mat4& m : w) box.extend(m.block<3, 1>(0, 3));
    return w.empty() ? 1.0 : std::max(1e-30, static_cast<double>(box.diagonal().norm()));
  };
  const double src_eps = 1e-6 * size_of(src_w), tgt_eps = 1e-6 * size_of(tgt_w);
  struct Bone {
    int s0, s1, t0, t1;
  };
  std::vector<Bone> bones;
  DirectionQuality q;
  for (size_t i = 0; i < map.pairs.size(); ++i)
    for (int c : children[i]) {
      const BonePair& a = map.pairs[i];
      const BonePair& b = map.pairs[c];
      const Eigen::Vector3f ds = src_w[b.source].block<3, 1>(0, 3) - src_w[a.source].block<3, 1>(0, 3);
      const Eigen::Vector3f dt = tgt_w[b.target].block<3, 1>(0, 3) - tgt_w[a.target].block<3, 1>(0, 3);
      if (ds.norm() <= src_eps || dt.norm() <= tgt_eps) continue;
      bones.push_back({a.source, b.source, a.target, b.target});
      q.bones.push_back({ss.names[a.source], ts.names[a.target], ss.names[b.source], ts.names[b.target], 0, 0});
    }
  std::vector<std::vector<double>> angles(bones.size());
  std::vector<Transform> sl(ss.rest), tl(ts.rest);
  std::vector<std::vector<float>> weights(std::max(ss.size(), ts.size()));  // morph weights sampled, unused
  SamplingCursor cs, ct;
  for (float t : times) {
    std::copy(ss.rest.begin(), ss.rest.end(), sl.begin());
    std::copy(ts.rest.begin(), ts.rest.end(), tl.begin());
    sample_clip_reference(source_clip, t, Extrapolation::Clamp, cs, sl, weights);
    sample_clip_reference(target_clip, t, Extrapolation::Clamp, ct, tl, weights);
    world_positions(ss, sl, lm, src_w);
    world_positions(ts, tl, lm, tgt_w);
    for (size_t b = 0; b < bones.size(); ++b) {
      const Eigen::Vector3d ds =
          (src_w[bones[b].s1].block<3, 1>(0, 3) - src_w[bones[b].s0].block<3, 1>(0, 3)).cast<double>();
      const Eigen::Vector3d dt =
          (tgt_w[bones[b].t1].block<3, 1>(0, 3) - tgt_w[bones[b].t0].block<3, 1>(0, 3)).cast<double>();
      if (ds.norm() <= src_eps || dt.norm() <= tgt_eps) continue;
      angles[b].push_back(std::atan2(ds.cross(dt).norm(), ds.dot(dt)) * 180 / M_PI);
    }
  }
  std::vector<double> all;
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  for (size_t b = 0; b < bones.size(); ++b) {
    q.bones[b].median_deg = median(angles[b]);
    for (double a : angles[b]) q.bones[b].max_deg = std::max(q.bones[b].max_deg, a);
    q.max_deg = std::max(q.max_deg, q.bones[b].max_deg);
    all.insert(all.end(), angles[b].begin(), angles[b].end());
  }
  q.median_deg = median(all);
  return q;
}

}  // namespace animkit::retarget
